# Images, float TIFF, .flo, JSON, cv::Mat interop, and the frame sources
# (image sequences, videos, cameras, stereo, the decode thread): everything
# that reads or writes files or hands frames between OpenCV and the engine.
strand_host_library(io
  PUBLIC strand_engine opencv_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE opencv_imgcodecs opencv_imgproc opencv_video opencv_videoio TIFF::TIFF)
