// fibertwin: motion planner and digital twin for robotic fiber positioners.
#include "tools/fibertwin/commands.h"

int main(int argc, char** argv) {
  return fibertwin::cli::run_cli(argc, argv);
}
