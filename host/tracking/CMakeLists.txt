# Trackers that follow an instrument or the rig over time.
# strand_motion: the needle's flow detector runs its tissue-motion segmentation.
# opencv_imgproc: the needle detectors (Otsu, HoughLinesP, Sobel, median).
strand_host_library(tracking PUBLIC strand_geometry strand_motion PRIVATE opencv_imgproc)
