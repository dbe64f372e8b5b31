"""The vehicle manifest, gates, the build of a whole vehicle and batches of builds."""
