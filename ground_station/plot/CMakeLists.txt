# ef_plot: line plots drawn with cairo (PNG, SVG, PDF) for efctl eval / report.
# GLOBAL: ef_plot is static, so its users in other folders link cairo too.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
ef_library(ef_plot
  SOURCES src/plot.cpp
  DEPS PkgConfig::CAIRO)

ef_test(ef_plot_test SOURCES test/plot_test.cpp DEPS ef_plot PNG::PNG LABELS unit)
