// Finding gnuplot, once for the report layer: whether it is on PATH, and which PNG terminal
// it has (pngcairo if this gnuplot has it, as Debian's gnuplot-nox does, else libgd's png).
#pragma once

#include <cstdlib>
#include <string>

namespace bedwave::report {

inline bool gnuplot_on_path() {
    return std::system("command -v gnuplot > /dev/null 2>&1") == 0;
}

inline std::string gnuplot_png_terminal() {
    return std::system("gnuplot -e 'set terminal' 2>&1 | grep -q pngcairo") == 0 ? "pngcairo"
                                                                                 : "png";
}

}  // namespace bedwave::report
