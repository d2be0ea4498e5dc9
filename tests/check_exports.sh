#!/bin/sh
# check_exports.sh LIB HEADER -- the exported ABI of libdisph.
#  (a) every exported function (nm -D type T) is called disph_*: nothing else
#      leaks (the linker's own _init / _fini are not the library's code);
#  (b) the exported disph_* functions are exactly the functions the header
#      declares with DISPH_API ("DISPH_API <type> *?name(").
# Prints the offending names and exits 1 on any difference.  POSIX sh.
set -u
if [ $# -ne 2 ]; then
  echo "usage: $0 LIB HEADER" >&2
  exit 2
fi
lib=$1
hdr=$2
for f in "$lib" "$hdr"; do
  if [ ! -r "$f" ]; then
    echo "check_exports: cannot read $f" >&2
    exit 2
  fi
done

syms=$(nm -D --defined-only "$lib") || {
  echo "check_exports: nm -D failed on $lib" >&2
  exit 2
}
# "ADDRESS TYPE NAME[@VERSION]" -> "TYPE NAME"
syms=$(printf '%s\n' "$syms" | awk 'NF >= 3 { n = $3; sub(/@.*/, "", n); print $2, n }')

status=0

# (a) exported code that is not disph_*
leaked=$(printf '%s\n' "$syms" |
  awk '$1 == "T" && $2 !~ /^disph_/ && $2 != "_init" && $2 != "_fini" { print $2 }' | sort -u)
if [ -n "$leaked" ]; then
  echo "check_exports: exported functions without the disph_ prefix:"
  printf '  %s\n' $leaked
  status=1
fi
# exported data or other symbols with the prefix (the ABI has functions only)
odd=$(printf '%s\n' "$syms" | awk '$1 != "T" && $2 ~ /^disph_/ { print $1 " " $2 }' | sort -u)
if [ -n "$odd" ]; then
  echo "check_exports: exported disph_ symbols that are not functions:"
  printf '%s\n' "$odd" | sed 's/^/  /'
  status=1
fi

# other exported globals without the prefix (e.g. the locks GCC makes for
# named "omp critical" sections): nothing but disph_ may be exported
other=$(printf '%s\n' "$syms" |
  awk '$1 ~ /^[BDRGSVW]$/ && $2 !~ /^disph_/ { print $1 " " $2 }' | sort -u)
if [ -n "$other" ]; then
  echo "check_exports: exported non-function symbols without the disph_ prefix:"
  printf '%s\n' "$other" | sed 's/^/  /'
  status=1
fi

# (b) exported disph_ functions == DISPH_API declarations
exported=$(printf '%s\n' "$syms" | awk '$1 == "T" && $2 ~ /^disph_/ { print $2 }' | sort -u)
declared=$(grep '^[[:space:]]*DISPH_API[[:space:]]' "$hdr" |
  sed -e 's/(.*//' -e 's/^.*[^A-Za-z0-9_]\([A-Za-z_][A-Za-z0-9_]*\)[[:space:]]*$/\1/' | sort -u)
if [ -z "$declared" ]; then
  echo "check_exports: no DISPH_API declarations found in $hdr"
  exit 1
fi
missing=""
for s in $declared; do
  printf '%s\n' "$exported" | grep -qx "$s" || missing="$missing $s"
done
extra=""
for s in $exported; do
  printf '%s\n' "$declared" | grep -qx "$s" || extra="$extra $s"
done
if [ -n "$missing" ]; then
  echo "check_exports: declared with DISPH_API in $hdr but not exported by $lib:"
  printf '  %s\n' $missing
  status=1
fi
if [ -n "$extra" ]; then
  echo "check_exports: exported by $lib but not declared with DISPH_API in $hdr:"
  printf '  %s\n' $extra
  status=1
fi

nd=$(printf '%s\n' "$declared" | wc -l | tr -d ' ')
ne=$(printf '%s\n' "$exported" | grep -c . | tr -d ' ')
if [ $status -eq 0 ]; then
  echo "check_exports: ok ($ne exported functions, $nd DISPH_API declarations)"
fi
exit $status
