# Sourced by the bench studies that take `BUILD WORK [SEEDS]`: sets B (the tools), T (the work
# folder), SEEDS, ROOT (the repository) and PY (Debian's python3 with h5py and numpy, not one
# earlier on PATH without them).
set -euo pipefail
B=$(cd "${1:-build}" && pwd)
T=$2
SEEDS=${3:-1 2 3}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PY=$([ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)
