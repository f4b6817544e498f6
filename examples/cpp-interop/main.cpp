// The caller's OpenCL objects run Strand: the first OpenCL device gets a
// context and a profiling, in-order queue made here, strand::opencl::wrap()
// turns them into a Backend, and a Frangi pipeline runs on it. Without an
// OpenCL device it says so and exits 0. The Vulkan half only shows that
// strand/vulkan_interop.hpp builds and that null handles are refused.
#include <CL/cl.h>
#include <strand/error.hpp>
#include <strand/frangi.hpp>
#include <strand/opencl_interop.hpp>
#include <strand/pipeline.hpp>
#include <strand/vulkan_interop.hpp>

#include <cstdio>
#include <exception>

namespace {

int runOnOpenCl() {
  cl_platform_id platform = nullptr;
  cl_uint platforms = 0;
  cl_device_id device = nullptr;
  cl_uint devices = 0;
  if (clGetPlatformIDs(1, &platform, &platforms) != CL_SUCCESS || platforms == 0 ||
      clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 1, &device, &devices) != CL_SUCCESS || devices == 0) {
    std::printf("opencl: no device, nothing to wrap\n");
    return 0;
  }
  cl_int status = CL_SUCCESS;
  cl_context context = clCreateContext(nullptr, 1, &device, nullptr, nullptr, &status);
  if (status != CL_SUCCESS) return std::fprintf(stderr, "interop: clCreateContext failed (%d)\n", status), 1;
  cl_command_queue queue = clCreateCommandQueue(context, device, CL_QUEUE_PROFILING_ENABLE, &status);
  if (status != CL_SUCCESS)
    return std::fprintf(stderr, "interop: clCreateCommandQueue failed (%d)\n", status), 1;

  int rc = 1;
  {
    // wrap() holds its own references, so ours can go at the end.
    const auto backend = strand::opencl::wrap({context, device, queue});
    strand::Image image(128, 96, 1, 0.1f);
    for (int x = 0; x < 128; ++x) image.at(x, 48) = 0.9f;
    strand::PipelineOptions options;
    options.readback = {"vesselness"};
    strand::Pipeline pipeline(*backend, 128, 96, options);
    strand::FrangiParams params;
    params.cAuto = true;
    pipeline.add(strand::makeFrangiStage(params));
    const strand::Image v = pipeline.wait(pipeline.submit(image)).outputs.at("vesselness");
    std::printf("opencl: %s, vesselness on the line %.4f\n", backend->info().name.c_str(), v.at(64, 48));
    rc = v.at(64, 48) > 0.1f ? 0 : 1;
  }
  clReleaseCommandQueue(queue);
  clReleaseContext(context);
  return rc;
}

}  // namespace

int main() {
  try {
    try {
      strand::vulkan::wrap(strand::vulkan::NativeHandles{});
      std::fprintf(stderr, "interop: vulkan::wrap accepted null handles\n");
      return 1;
    } catch (const strand::Error& e) {
      std::printf("vulkan: null handles refused: %s\n", e.what());
    }
    return runOnOpenCl();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "interop: %s\n", e.what());
    return 1;
  }
}
