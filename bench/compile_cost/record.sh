#!/usr/bin/env bash
# Compiler launcher of the CTRL_COMPILE_REPORT build: runs one compile command under
# /usr/bin/time and appends "<object file> <user seconds> <peak kB>" to the report file given as
# the first argument. The compiler's exit status is passed through.
report=$1
shift
object=unknown
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  if [[ ${args[i]} == -o ]]; then object=${args[i + 1]}; fi
done
measure=$(mktemp)
/usr/bin/time -f "%U %M" -o "$measure" "$@"
status=$?
echo "$(basename "$object") $(cat "$measure")" >>"$report"
rm -f "$measure"
exit $status
