#include "render/cli.h"

int main(int argc, char** argv) { return solidray::run_cli(argc, argv); }
