#!/bin/sh
# Assembles the browser viewer of a run: RUN/view/ (index.html, viewer.js and the pinned
# JavaScript dependencies of package-lock.json, vendored from the npm registry once into
# pipeline/viewer/node_modules). Open it with
#   python3 -m http.server -d RUN 8000   and then   http://localhost:8000/view/
# Needs RUN/surface/ (runup surface RUN/run -o RUN/surface) and Node.js's npm.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
run=${1:?usage: build.sh RUN_FOLDER}
[ -f "$run/surface/surfaces.json" ] || { echo "build.sh: $run/surface/surfaces.json missing (run: runup surface $run/run -o $run/surface)" >&2; exit 1; }
command -v npm >/dev/null || { echo "build.sh: npm (Node.js) is needed to vendor three.js" >&2; exit 1; }
# npm ci once per lock file (npm dates the files it unpacks in 1985: a stamp of our own).
stamp="$here/node_modules/.runup-lock"
if [ ! -f "$stamp" ] || [ "$here/package-lock.json" -nt "$stamp" ]; then
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
  touch "$stamp"
fi
t="$here/node_modules/three"
v="$run/view"
mkdir -p "$v/vendor/build" "$v/vendor/jsm/loaders" "$v/vendor/jsm/utils" "$v/vendor/jsm/controls" "$v/vendor/jsm/webxr"
cp "$here/index.html" "$here/viewer.js" "$v/"
cp "$t/build/three.module.js" "$t/build/three.core.js" "$v/vendor/build/"
cp "$t/LICENSE" "$v/vendor/"
cp "$t/examples/jsm/loaders/GLTFLoader.js" "$v/vendor/jsm/loaders/"
cp "$t/examples/jsm/utils/BufferGeometryUtils.js" "$t/examples/jsm/utils/SkeletonUtils.js" "$v/vendor/jsm/utils/"
cp "$t/examples/jsm/controls/OrbitControls.js" "$t/examples/jsm/controls/PointerLockControls.js" "$v/vendor/jsm/controls/"
cp "$t/examples/jsm/webxr/VRButton.js" "$v/vendor/jsm/webxr/"
echo "viewer: $v/index.html (python3 -m http.server -d $run 8000, then http://localhost:8000/view/)"
