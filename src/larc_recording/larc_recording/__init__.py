"""Recording of the LARC stack: rosbag2 writer, fast CDR codecs and the recorder node."""
