"""Files: HDF5 result files (:mod:`.results`), periodic branches written by the analyses
(:mod:`.branches`) and the standalone C export (:mod:`.export`)."""
