# Affine motion removal, min-cut motion segmentation, region axes, and the
# overlay that draws them (cv::Mat, hence strand_io in the public part).
strand_host_library(motion
  PUBLIC strand_engine strand_io Eigen3::Eigen
  PRIVATE Boost::headers opencv_core opencv_imgcodecs opencv_imgproc)
