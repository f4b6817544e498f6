# Camera models, stereo and planar-mirror geometry, calibration and rig files.
strand_host_library(geometry
  PUBLIC strand_engine strand_io Eigen3::Eigen opencv_core
  PRIVATE opencv_calib3d opencv_features2d opencv_imgproc opencv_imgcodecs)
