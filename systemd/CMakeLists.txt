# systemd/: unit, sysusers and tmpfiles files (added by the cell-integration issue).
