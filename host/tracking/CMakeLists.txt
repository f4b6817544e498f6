# Trackers that follow an instrument or the rig over time.
strand_host_library(tracking PUBLIC strand_geometry)
