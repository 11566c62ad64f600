# Sourced by the bench scripts (benches/pinocchio/run.sh, benches/scale/run.sh):
# Pinocchio's headers and libraries from the cmeel prefix of a virtual
# environment, and a program built against them.

# pinocchio_env VENV: sets inc and lib, and puts lib on LD_LIBRARY_PATH.
pinocchio_env() {
    local venv="$1" prefix
    prefix="$("$venv/bin/python" -c 'import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).parent.parent / "cmeel.prefix")' 2>/dev/null || true)"
    if [ ! -d "$prefix/include/pinocchio" ]; then
        prefix="$(ls -d "$venv"/lib/python3*/site-packages/cmeel.prefix | head -n 1)"
    fi
    pinocchio_prefix="$prefix"
    inc="$prefix/include"
    lib="$prefix/lib"
    export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

# build_against_pinocchio SRC EXE: g++ -O3 -march=native, rebuilt when SRC (or
# kinematics_ways.hpp, which both programs include) is
# newer. Pinocchio's own compile definitions (from its CMake config), the
# algorithms header-only so that -march=native applies to them, Eigen's
# alignment pinned to 16 bytes to match the wheel's libraries.
build_against_pinocchio() {
    local src="$1" exe="$2"
    mkdir -p "$(dirname "$exe")"
    local ways
    ways="$(dirname "${BASH_SOURCE[0]}")/kinematics_ways.hpp"
    if [ -x "$exe" ] && [ ! "$src" -nt "$exe" ] && [ ! "$ways" -nt "$exe" ]; then
        return 0
    fi
    echo "building $exe (a minute or two)..." >&2
    g++ -std=c++17 -O3 -march=native -DNDEBUG \
        -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1 \
        -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
        -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
        -I"$inc" -I"$inc/eigen3" -I"$inc/urdfdom_headers" -I"$inc/urdfdom" \
        "$src" -o "$exe" \
        -L"$lib" -Wl,-rpath,"$lib" \
        -lpinocchio_parsers -lpinocchio_default -lurdfdom_model \
        -lboost_filesystem -lboost_serialization -lconsole_bridge
}
