# daemon/report: the ISO 9283 test report of a stored run as one self-contained HTML page (inline
# CSS and SVG plots), plus its results as JSON and CSV. Pure: plain structs and JSON in, strings
# out; no sockets and no files (the cellbench CLI fetches the data and writes the files).
cellbench_add_library(report
  SOURCES
    src/html_text.cpp
    src/svg_plot.cpp
    src/measurement_uncertainty.cpp
    src/characteristic_table.cpp
    src/sample_analysis.cpp
    src/report_renderer.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS cellbench::iso9283 Eigen3::Eigen)
