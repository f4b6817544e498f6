# The benchmark programs: strand_bench (the suite behind `make bench`) and
# strand_microbench (Google Benchmark, cpu backend vs the OpenCV baseline).
find_package(benchmark REQUIRED)

# The OpenCV-composed Frangi baseline both programs time.
add_library(strand_bench_baseline STATIC ${CMAKE_CURRENT_SOURCE_DIR}/opencv_baseline.cpp)
target_include_directories(strand_bench_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strand_bench_baseline PUBLIC strand_engine opencv_core PRIVATE strand_warnings opencv_imgproc)

add_executable(strand_bench ${CMAKE_CURRENT_SOURCE_DIR}/strand_bench.cpp)
target_link_libraries(strand_bench PRIVATE strand_bench_baseline strand_cli strand_eval strand_io CLI11::CLI11
                                           strand_warnings)
# Where bench/skimage_frangi.py lives.
target_compile_definitions(strand_bench PRIVATE STRAND_BENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(strand_microbench ${CMAKE_CURRENT_SOURCE_DIR}/frangi_microbench.cpp)
target_link_libraries(strand_microbench PRIVATE strand_bench_baseline strand_eval strand_io benchmark::benchmark
                                                strand_warnings)

# The per-core float peak and memory bandwidth behind the roofline note.
add_executable(strand_cpu_peak_bench ${CMAKE_CURRENT_SOURCE_DIR}/cpu_peak_bench.cpp)
target_link_libraries(strand_cpu_peak_bench PRIVATE strand_warnings)

set_target_properties(strand_bench strand_microbench strand_cpu_peak_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                                                      ${CMAKE_BINARY_DIR})

# The stereo device stages (remap, project, deproject, reproject) on every
# backend next to cv::remap, cv::projectPoints and cv::reprojectImageTo3D.
add_executable(strand_stereo_bench ${CMAKE_CURRENT_SOURCE_DIR}/stereo_bench.cpp)
target_link_libraries(strand_stereo_bench PRIVATE strand_cli strand_eval strand_geometry strand_io opencv_calib3d opencv_imgproc
                                                  CLI11::CLI11 strand_warnings)
set_target_properties(strand_stereo_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_flow_bench: the Brox flow stage on every backend next to OpenCV's
# DeepFlow (contrib optflow module) and DIS (video module) on the Sintel
# pairs (docs/optical-flow.md).
find_package(OpenCV REQUIRED COMPONENTS optflow video)
add_executable(strand_flow_bench ${CMAKE_CURRENT_SOURCE_DIR}/flow_bench.cpp)
target_link_libraries(strand_flow_bench PRIVATE strand_cli strand_eval strand_io opencv_imgproc opencv_optflow opencv_video
                                                CLI11::CLI11 strand_warnings)
set_target_properties(strand_flow_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_gpu_bench: the GPU targets in one self-contained program for a lent
# GPU machine (docs/gpu-benchmark.md). It links the engine (statically, the
# shared library's objects) and header-only libraries alone, no OpenCV and no
# host/ library, so that the binary plus the Vulkan, OpenCL and oneTBB runtime
# libraries run on a bare machine.
add_executable(strand_gpu_bench ${CMAKE_CURRENT_SOURCE_DIR}/gpu_bench.cpp
                                ${CMAKE_CURRENT_SOURCE_DIR}/plain_bench_inputs.cpp)
target_link_libraries(strand_gpu_bench PRIVATE strand_engine_static CLI11::CLI11 nlohmann_json::nlohmann_json
                                               strand_warnings)
set_target_properties(strand_gpu_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_needle_filter_bench: updates per second of the needle fusion EKF,
# history rewinds included (docs/needle-tracking.md).
add_executable(strand_needle_filter_bench ${CMAKE_CURRENT_SOURCE_DIR}/needle_filter_bench.cpp)
target_link_libraries(strand_needle_filter_bench PRIVATE strand_tracking benchmark::benchmark strand_warnings)
set_target_properties(strand_needle_filter_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_needle_detectors_bench: time per frame of the needle Hough and
# weighted RANSAC detectors at 480x480 (docs/needle-tracking.md).
add_executable(strand_needle_detectors_bench ${CMAKE_CURRENT_SOURCE_DIR}/needle_detectors_bench.cpp)
target_link_libraries(strand_needle_detectors_bench PRIVATE strand_tracking strand_eval benchmark::benchmark
                                                            strand_warnings)
set_target_properties(strand_needle_detectors_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_c_api_bench: the C API's throughput and latency overhead over the
# C++ Pipeline on the same frames (docs/embedding.md, "C API").
if(TARGET strand_c)
  add_executable(strand_c_api_bench ${CMAKE_CURRENT_SOURCE_DIR}/c_api_bench.cpp
                                    ${CMAKE_CURRENT_SOURCE_DIR}/plain_bench_inputs.cpp)
  target_link_libraries(strand_c_api_bench PRIVATE strand_c strand_engine CLI11::CLI11 nlohmann_json::nlohmann_json
                                                   strand_warnings)
  set_target_properties(strand_c_api_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# strand_gst_bench: appsrc ! strandfrangi ! appsink next to the direct C++
# pipeline on the same frames (docs/embedding.md, "GStreamer"). Only with the
# GStreamer dev packages; it loads the plugin from the build tree.
include(${PROJECT_SOURCE_DIR}/bindings/gstreamer/find_gstreamer.cmake)
if(STRAND_GSTREAMER_FOUND)
  pkg_check_modules(GST_APP IMPORTED_TARGET gstreamer-app-1.0)
endif()
if(STRAND_GSTREAMER_FOUND AND GST_APP_FOUND)
  add_executable(strand_gst_bench ${CMAKE_CURRENT_SOURCE_DIR}/gstreamer_bench.cpp)
  target_link_libraries(strand_gst_bench PRIVATE strand_engine strand_eval PkgConfig::GST PkgConfig::GST_APP
                                                 CLI11::CLI11 nlohmann_json::nlohmann_json strand_warnings)
  target_compile_options(strand_gst_bench PRIVATE -Wno-pedantic)
  target_compile_definitions(strand_gst_bench PRIVATE STRAND_GST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/gstreamer")
  set_target_properties(strand_gst_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_dependencies(strand_gst_bench gststrand)
endif()

# strand_pipeline_overhead_bench: the C++ Pipeline on raw frames, the
# baseline bench/python_overhead.py compares the Python module against.
add_executable(strand_pipeline_overhead_bench ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_overhead_bench.cpp)
target_link_libraries(strand_pipeline_overhead_bench PRIVATE strand_engine CLI11::CLI11 nlohmann_json::nlohmann_json
                                                             strand_warnings)
set_target_properties(strand_pipeline_overhead_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_needle_flow_bench: time per frame of the tissue-motion needle
# detector on each backend (docs/needle-tracking.md).
add_executable(strand_needle_flow_bench ${CMAKE_CURRENT_SOURCE_DIR}/needle_flow_detector_bench.cpp)
target_link_libraries(strand_needle_flow_bench PRIVATE strand_cli strand_eval strand_tracking strand_io CLI11::CLI11
                                                       strand_warnings)
set_target_properties(strand_needle_flow_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_embed_bench: Pipeline frames/s and latency per way a frame enters it
# (Image, 8-bit grey / BGRx views converted on the device, device buffers;
# docs/embedding.md). Engine-only, like strand_gpu_bench.
add_executable(strand_embed_bench ${CMAKE_CURRENT_SOURCE_DIR}/embed_bench.cpp)
target_link_libraries(strand_embed_bench PRIVATE strand_engine CLI11::CLI11 nlohmann_json::nlohmann_json strand_warnings)
set_target_properties(strand_embed_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_thread_iteration_bench: time per frame of the thread tracker's
# curve iteration, given the segmented images (docs/thread-tracking.md).
add_executable(strand_thread_iteration_bench ${CMAKE_CURRENT_SOURCE_DIR}/thread_iteration_bench.cpp)
target_link_libraries(strand_thread_iteration_bench PRIVATE strand_tracking strand_eval benchmark::benchmark
                                                            strand_warnings)
set_target_properties(strand_thread_iteration_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_needle_tracker_bench: frames per second of the whole fused needle
# tracker at 480x480 and each stage's share (docs/needle-tracking.md).
add_executable(strand_needle_tracker_bench ${CMAKE_CURRENT_SOURCE_DIR}/needle_tracker_bench.cpp)
target_link_libraries(strand_needle_tracker_bench PRIVATE strand_cli strand_eval strand_tracking strand_io CLI11::CLI11
                                                          strand_warnings)
set_target_properties(strand_needle_tracker_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_soak: RSS, device memory and results over 10 000 frames per backend,
# and several pipelines on several threads (docs/reliability.md, "Soak and
# faults"). It reads the engine's internal allocation counter.
add_executable(strand_soak ${CMAKE_CURRENT_SOURCE_DIR}/soak.cpp)
target_link_libraries(strand_soak PRIVATE strand_engine CLI11::CLI11 nlohmann_json::nlohmann_json strand_warnings)
target_include_directories(strand_soak PRIVATE ${PROJECT_SOURCE_DIR}/engine)
set_target_properties(strand_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# strand_thread_tracker_bench: the stereo thread tracker's tracking step and
# whole pipeline per backend, JSON lines (docs/thread-tracking.md, "Speed").
add_executable(strand_thread_tracker_bench ${CMAKE_CURRENT_SOURCE_DIR}/thread_tracker_bench.cpp)
target_link_libraries(strand_thread_tracker_bench PRIVATE strand_tracking strand_eval CLI11::CLI11
                                                          nlohmann_json::nlohmann_json strand_warnings)
set_target_properties(strand_thread_tracker_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
