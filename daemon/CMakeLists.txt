# daemon/: wiring, control API, orchestration, storage, systemd integration, and the cellbench CLI.
add_subdirectory(cli)
