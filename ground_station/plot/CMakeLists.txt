# ef_plot: dependency-free line-plot rasteriser (PNG via ef_dataset) for efctl eval / report.
ef_library(ef_plot
  SOURCES src/plot.cpp
  PUBLIC_DEPS ef_dataset)

ef_test(ef_plot_test SOURCES test/plot_test.cpp DEPS ef_plot PNG::PNG LABELS unit)
