# closures: pure KTGM, g0 and drag functions (header templates) plus the name registries.
# Depends on nothing else in bedwave.
bedwave_library(NAME bedwave_closures)
