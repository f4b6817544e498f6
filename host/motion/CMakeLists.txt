# Affine motion removal, min-cut motion segmentation, region axes.
strand_host_library(motion
  PUBLIC strand_engine Eigen3::Eigen
  PRIVATE strand_io Boost::headers opencv_core opencv_imgcodecs)
