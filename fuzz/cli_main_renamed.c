/* cli/main.c with its main() renamed, so fuzz_cli_args can call the dispatcher in-process. */
#define main ss_cli_main
int ss_cli_main(int argc, char **argv);
#include "../cli/main.c"
