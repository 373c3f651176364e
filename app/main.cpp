#include "app/cli.hpp"

int main(int argc, char** argv) {
    return bedwave::app::main(argc, argv);
}
