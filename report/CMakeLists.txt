# The rendering layer: report.html / report.md and their figures (gnuplot), from a run
# directory's summary.json and results.h5. The analysis it draws stays in compare/.
bedwave_library(NAME bedwave_report
  PUBLIC_LIBS bedwave_compare bedwave_core)
