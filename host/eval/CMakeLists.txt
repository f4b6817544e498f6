# Accuracy evaluation, synthetic scenes with known ground truth, and the
# benchmark helpers shared by `strand bench` and bench/.
strand_host_library(eval INTERNAL
  PUBLIC strand_engine strand_io strand_geometry strand_motion strand_tracking
  PRIVATE opencv_calib3d opencv_imgproc opencv_imgcodecs)
