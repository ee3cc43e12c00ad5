#!/usr/bin/env bash
# End-to-end checks of arfluid's command-line contract (docs/formats.md): exit codes
# and one-line messages for bad input. Usage: cli_contract.sh path/to/arfluid
set -u
ARFLUID=$1
source "$(dirname "$0")/expect.sh"

expect help 0 "Usage" -- "$ARFLUID" --help
expect version 0 "^arfluid [0-9]+\.[0-9]+\.[0-9]+" -- "$ARFLUID" --version
expect unknown_command 2 "frobnicate" -- "$ARFLUID" frobnicate
expect unknown_option 2 "--no-such-option" -- "$ARFLUID" --no-such-option

# Each stage appends its own checks in the files beside this one.
for extra in "$(dirname "$0")"/cli_*.inc.sh; do
  [[ -e $extra ]] && source "$extra"
done

echo "$passes passed, $fails failed"
[[ $fails -eq 0 ]]
