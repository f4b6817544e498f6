# Trackers that follow an instrument or the rig over time. The needle's flow
# detector runs the tissue-motion segmentation of strand_motion.
strand_host_library(tracking PUBLIC strand_geometry strand_motion)
