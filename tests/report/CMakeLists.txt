# The report renderer (cellbench::report) on small known data: pure, no daemon.
cellbench_add_test(report_renderer_test
  SOURCES report_renderer_test.cpp svg_plot_test.cpp sample_analysis_test.cpp
  LIBS cellbench::report nlohmann_json::nlohmann_json)
cellbench_regex_sources(svg_plot_test.cpp report_renderer_test.cpp)
