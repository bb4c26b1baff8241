/* PLACEHOLDER: replaced by the real command. */
#include "args.h"
#include "commands.h"

int cmd_sh(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    cli_error("sh: not available in this build yet");
    return CLI_FAIL;
}
