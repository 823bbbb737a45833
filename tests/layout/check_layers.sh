#!/usr/bin/env bash
# check_layers.sh -- every #include between the project's folders points one way.
#
# The folders form layers; a file may include headers of its own folder and of the layers
# listed for it below, never of a layer above it:
#   core/base      status codes, the RNG                       (nothing)
#   core/foam      the foam geometry all three models share     base
#   core           the model interface, meanfield, kinetic      base foam
#   core/network   the network model                            base foam core
#   codec          the JSON codec (requests, specs, provenance) the core layers
#   server         the daemon                                   the core layers, codec
#   mpi            foam-ensemble                                the core layers, codec
#   client         foamctl (talks only HTTP)                    (nothing)
# A header is found by its name in the folders above (names are unique across them). Prints
# each include that breaks the order and exits 1 if there is one.
set -euo pipefail
cd "${1:-$(dirname "$0")/../..}"
folders=(core/base core/foam core core/network codec server mpi client)
declare -A allowed=(
  [core/base]="core/base"
  [core/foam]="core/base core/foam"
  [core]="core/base core/foam core"
  [core/network]="core/base core/foam core core/network"
  [codec]="core/base core/foam core core/network codec"
  [server]="core/base core/foam core core/network codec server"
  [mpi]="core/base core/foam core core/network codec mpi"
  [client]="client"
)
declare -A home=()
for d in "${folders[@]}"; do
  for h in "$d"/*.h; do
    [ -e "$h" ] || continue
    name=${h##*/}
    if [ -n "${home[$name]:-}" ]; then
      echo "check_layers: header name $name is in both ${home[$name]} and $d"
      exit 1
    fi
    home[$name]=$d
  done
done
bad=0 checked=0
for d in "${folders[@]}"; do
  for f in "$d"/*.c "$d"/*.h; do
    [ -e "$f" ] || continue
    while IFS= read -r inc; do
      checked=$((checked + 1))
      to=${home[$inc]:-}
      [ -n "$to" ] || continue # a generated or system header
      case " ${allowed[$d]} " in
        *" $to "*) ;;
        *) echo "$f includes $inc from $to: $d may include only from ${allowed[$d]}"; bad=1 ;;
      esac
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
  done
done
echo "check_layers: $checked includes in ${#folders[@]} folders checked"
exit $bad
