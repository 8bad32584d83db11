# iso9283/: pure ISO 9283 library (Eigen only). Targets are added by the ISO 9283 issue.
