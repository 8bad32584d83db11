# config/: configuration files installed with the daemon (added by the daemon issue).
