#!/bin/sh
# A sweep's HDF5 file read back with Debian's h5py (/usr/bin/python3, not a
# python3 on PATH that may lack it): check_h5.py compares it with the CSV.
# Skipped (77) without python3-h5py. usage: test_hdf5.sh NANOSTAGE_EXE TMPDIR
set -u
exe=$1 tmp=$2
here=$(cd "$(dirname "$0")" && pwd)
/usr/bin/python3 -c "import h5py" 2>/dev/null || { echo "test_hdf5: no python3-h5py: skipped"; exit 77; }
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp" || exit 1
"$exe" run "$here/sweep_job.lua" -o h5 || exit 1
/usr/bin/python3 "$here/check_h5.py" h5/sw
