#!/usr/bin/env bash
# The Python package's part of CI, run by .ci/run after the Rust tests (and
# after `cargo build --release`, whose binary the tests compare with):
# install the package exactly as the README says, then its tests.
#
# The test tools are not pinned: numpy and pytest are the package's
# ordinary, stable dependencies, and the tests use only their long-standing
# API (numpy.frombuffer/array_equal, pytest.raises). maturin is pinned to a
# range by python/pyproject.toml.
set -euo pipefail
cd "$(dirname "$0")/.."

python=${PYTHON:-python3}
bin=${QUADFRAME_BIN:-$PWD/target/release/quadframe}
[ -x "$bin" ] || { echo "python/ci.sh: no binary at $bin (run cargo build --release first)" >&2; exit 1; }

"$python" -m pip install --quiet pytest numpy
"$python" -m pip install --quiet ./python

# From outside the source tree, so that `import quadframe` is the
# installed module.
cd python/tests
QUADFRAME_BIN="$bin" "$python" -m pytest -q -p no:cacheprovider .
