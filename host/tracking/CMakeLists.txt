# Trackers that follow an instrument or the rig over time.
# opencv_imgproc: the needle detectors (Otsu, HoughLinesP, Sobel, median).
strand_host_library(tracking PUBLIC strand_geometry PRIVATE opencv_imgproc)
