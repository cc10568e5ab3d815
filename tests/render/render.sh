#!/usr/bin/env bash
# Renderer tests driven by ctest: render.sh maps|png|cli|montage|sod BUILD_DIR. Each check prints its number.
set -u -o pipefail
T=$1; B=$2
TR=$B/tests/test_render; R=$B/bin/spmhd-render
W=$(mktemp -d /tmp/spmhd-render-$T.XXXXXX); trap 'rm -rf "$W"' EXIT
fail=0
check() { # check NAME VALUE OP LIMIT
  if awk -v v="$2" -v l="$4" "BEGIN{exit !(v $3 l)}"; then echo "ok   $1 = $2 ($3 $4)"; else echo "FAIL $1 = $2 (want $3 $4)"; fail=1; fi
}
# expect_error NAME NEEDLE COMMAND...: non-zero exit and a one-line message containing NEEDLE
expect_error() {
  local name=$1 needle=$2; shift 2
  if "$@" > "$W/out" 2> "$W/err"; then echo "FAIL $name: exit 0"; fail=1; return; fi
  if [ "$(wc -l < "$W/err")" -eq 1 ] && grep -qF -- "$needle" "$W/err"; then echo "ok   $name: $(cat "$W/err")"
  else echo "FAIL $name: message '$(cat "$W/err")' lacks '$needle' or is not one line"; fail=1; fi
}

case $T in
maps|png) $TR $T $W || fail=1 ;;
cli)
  $TR maps $W > $W/maps.log || { cat $W/maps.log; fail=1; }
  S=$W/lattice3d.h5
  # Profile CSV of u = 3 + 5x along x through the centre: least-squares slope over 0.2 < x < 0.8
  # (away from the periodic jump of the linear field). Measured 5.0155 (un-normalised; the lattice's
  # summation error on this line, see test_render.cpp) and 5.0000 with -normalise; tolerances 3e-2, 1e-3.
  $R $S --profile x -field u -profile_npts 200 -o $W/p.csv > /dev/null || fail=1
  slope=$(awk -F, 'NR>1 && $1>0.2 && $1<0.8 {n++; sx+=$1; sy+=$2; sxx+=$1*$1; sxy+=$1*$2}
                   END{print (n*sxy-sx*sy)/(n*sxx-sx*sx)}' $W/p.csv)
  check "CSV profile slope of u" "$(awk -v s=$slope 'BEGIN{print (s-5)<0?5-s:s-5}')" "<" 3e-2
  $R $S --profile x -field u -profile_npts 200 -normalise -o $W/pn.csv > /dev/null || fail=1
  slope=$(awk -F, 'NR>1 && $1>0.2 && $1<0.8 {n++; sx+=$1; sy+=$2; sxx+=$1*$1; sxy+=$1*$2}
                   END{print (n*sxy-sx*sy)/(n*sxx-sx*sx)}' $W/pn.csv)
  check "CSV profile slope of u, -normalise" "$(awk -v s=$slope 'BEGIN{print (s-5)<0?5-s:s-5}')" "<" 1e-3
  check "CSV profile rows" "$(($(wc -l < $W/p.csv) - 1))" "==" 200
  head -1 $W/p.csv | grep -qx "x,u" && echo "ok   CSV header x,u" || { echo "FAIL CSV header $(head -1 $W/p.csv)"; fail=1; }
  # A directory renders its last snap_*.h5 (here the 3D lattice, not the 2D one).
  cp $W/lattice2d.h5 $W/snap_00001.h5; cp $S $W/snap_00002.h5
  # PNG through the command line: uniform rho = 2 (normalised slice: exact) with -vmin 0
  # -vmax 2*255/128 is viridis entry 128, (33,145,140), at the map centre (canvas pixel
  # kMapLeft + 32, kMapTop + 32 for -npix 64).
  $R $W -field rho -render slice -normalise -npix 64 -vmin 0 -vmax 3.984375 -o $W/r.png > /dev/null 2>&1 || { echo "FAIL render of a directory"; fail=1; }
  read -r w h r g b < <($TR pixel $W/r.png 48 72)
  check "PNG width (map + colour bar + labels)" "${w:-0}" ">" 120
  check "PNG height (map + title)" "${h:-0}" ">" 64
  check "PNG map centre colour distance from (33,145,140)" "$(awk -v r=${r:-0} -v g=${g:-0} -v b=${b:-0} 'function a(x){return x<0?-x:x} BEGIN{print a(r-33)+a(g-145)+a(b-140)}')" "==" 0
  # -log with limits in field units: log10(2) / log10(4) = 0.5 is viridis at 127.5/255, (33,144,140).
  $R $S -field rho -render slice -normalise -npix 64 -log -vmin 1 -vmax 4 -o $W/l.png > /dev/null 2>&1 || { echo "FAIL -log render"; fail=1; }
  read -r w h r g b < <($TR pixel $W/l.png 48 72)
  check "-log PNG map centre colour distance from (33,144,140)" "$(awk -v r=${r:-0} -v g=${g:-0} -v b=${b:-0} 'function a(x){return x<0?-x:x} BEGIN{print a(r-33)+a(g-144)+a(b-140)}')" "==" 0
  # Bad input: non-zero exit and a one-line message naming the option or file.
  expect_error "unknown field" "-field" $R $S -field rhox
  expect_error "unreadable file" "$W/none.h5" $R $W/none.h5
  expect_error "B of a hydro snapshot" "-field Bx" $R $S -field Bx
  expect_error "bad profile axis" "-profile" $R $S --profile w
  expect_error "no snapshot" "no snapshot" $R -field rho
  expect_error "misspelt option" "unknown option -feild" $R $S -feild rho -o $W/m.png
  expect_error "stray argument" "argument 'junk'" $R $S junk -field rho -o $W/m.png
  $R $S -field rho -render slice -npix 32 -vmin -0.5 -vmax 4 -o $W/neg.png > /dev/null 2>&1 && echo "ok   a negative option value is not a stray argument" \
    || { echo "FAIL -vmin -0.5 refused"; fail=1; }
  # Options with nothing to choose: -render on a 2D snapshot (its map is the field), -slice_pos
  # without a cross-section; -log on a signed field says how many pixels it cannot show (Orszag-Tang
  # at t = 0: v_x = -sin(2 pi y), half the map negative).
  expect_error "-render on a 2D snapshot" "-render slice: a 2D snapshot" $R $W/lattice2d.h5 -field rho -render slice -o $W/m.png
  expect_error "-slice_pos with a column map" "-slice_pos: only with -render slice" $R $S -field rho -slice_pos 0.3 -o $W/m.png
  $B/bin/spmhd -setup orszag_tang -nx 16 -t_final 0 -output_dir $W/ot -quiet > /dev/null 2>&1 || { echo "FAIL Orszag-Tang snapshot"; fail=1; }
  n=$($R $W/ot/snap_00000.h5 -field vx -log -npix 32 -o $W/v.png | sed -n 's/.*-log: \([0-9]*\) of 1024 pixels of vx are not positive.*/\1/p')
  check "-log: non-positive pixels of v_x in a 32x32 map" "${n:-0}" "==" 512
  $R -help > $W/help 2>&1 && grep -q -- "-render <now column" $W/help && echo "ok   -help lists -render" || { echo "FAIL -help"; fail=1; }
  ;;
montage)
  # -montage: tiles of two sizes (-npix 64 and 32 maps of the 3D lattice) side by side in cells of
  # the larger tile's size (layout in render.hpp: gap 8, label strip 22), each tile's pixels copied
  # unchanged below its label; three tiles default to ceil(sqrt 3) = 2 columns; a missing tile is an
  # error naming the file.
  $TR maps $W > $W/maps.log || { cat $W/maps.log; fail=1; }
  $R $W/lattice3d.h5 -field u -render slice -npix 64 -o $W/big.png > /dev/null || fail=1
  $R $W/lattice3d.h5 -field u -render slice -npix 32 -o $W/small.png > /dev/null || fail=1
  $R -montage $W/big.png $W/small.png -montage_cols 2 -o $W/panel.png > /dev/null || fail=1
  read -r bw bh _ < <($TR pixel $W/big.png 0 0)
  read -r pw ph _ < <($TR pixel $W/panel.png 0 0)
  check "panel width 2 (w + 8) + 8" "${pw:-0}" "==" $((2 * (${bw:-0} + 8) + 8))
  check "panel height h + 22 + 16" "${ph:-0}" "==" $((${bh:-0} + 22 + 16))
  same() { # same FILE X Y PANEL_X PANEL_Y [PANEL]: colour distance between a tile pixel and its panel pixel
    read -r _ _ r g b < <($TR pixel $1 $2 $3); read -r _ _ R G B < <($TR pixel ${6:-$W/panel.png} $4 $5)
    awk -v r=${r:-0} -v g=${g:-0} -v b=${b:-0} -v R=${R:--999} -v G=${G:-0} -v B=${B:-0} 'function a(x){return x<0?-x:x} BEGIN{print a(r-R)+a(g-G)+a(b-B)}'
  }
  check "first tile's map pixel in the panel" "$(same $W/big.png 48 72 $((8 + 48)) $((8 + 22 + 72)))" "==" 0
  check "second tile's map pixel in the panel" "$(same $W/small.png 30 50 $((8 + bw + 8 + 30)) $((8 + 22 + 50)))" "==" 0
  read -r sw _ < <($TR pixel $W/small.png 0 0)
  check "smaller tile is narrower" "${sw:-0}" "<" $((bw - 16))
  read -r _ _ r g b < <($TR pixel $W/panel.png $((8 + bw + 8 + sw + 8)) $((8 + 22 + 100)))
  check "white right of the smaller tile in its cell" "$((${r:-0} + ${g:-0} + ${b:-0}))" "==" 765
  # the label strip holds text: dark pixels in the first tile's strip ("big": 3 glyphs), none in the gap above
  check "label pixels drawn" "$($TR dark $W/panel.png 8 8 $((8 + bw)) 30)" ">" 30
  check "no dark pixels in the top gap" "$($TR dark $W/panel.png 0 0 $pw 8)" "==" 0
  $R -montage $W/big.png $W/small.png $W/big.png -o $W/p3.png > /dev/null || fail=1
  read -r w3 h3 _ < <($TR pixel $W/p3.png 0 0)
  check "3 tiles: 2 columns" "${w3:-0}" "==" $((2 * (bw + 8) + 8))
  check "3 tiles: 2 rows" "${h3:-0}" "==" $((2 * (bh + 22 + 8) + 8))
  # ':TEXT' is an empty cell of the same size labelled TEXT: white but for its "no image" text.
  $R -montage $W/big.png :failed $W/small.png -o $W/pe.png > /dev/null || fail=1
  read -r we he _ < <($TR pixel $W/pe.png 0 0)
  check "3 cells with an empty one: same size as 3 tiles" "$((${we:-0} * 10000 + ${he:-0}))" "==" $((w3 * 10000 + h3))
  read -r _ _ r g b < <($TR pixel $W/pe.png $((8 + bw + 8 + 10)) $((8 + 22 + 10)))
  check "empty cell is white" "$((${r:-0} + ${g:-0} + ${b:-0}))" "==" 765
  check "same third tile pixel with an empty cell before it" "$(same $W/small.png 30 50 $((8 + 30)) $((8 + bh + 22 + 8 + 22 + 50)) $W/pe.png)" "==" 0
  expect_error "missing tile" "$W/none.png" $R -montage $W/big.png $W/none.png -o $W/x.png
  expect_error "no tiles" "no PNG files" $R -montage -o $W/x.png
  expect_error "only empty cells" "no PNG files" $R -montage :a :b -o $W/x.png
  ;;
sod)
  # Sod at t = 0.2 (options/sod.opts): the exact profile of -reference sod has Toro's (2009, table 4.3,
  # test 1) star densities 0.42632 | 0.26557 at x = 0.1 | 0.25 (to 1e-4), and the SPH profile is within
  # L1 7e-3 of it over |x| < 0.4 (measured 4.8e-3; tests/cases' sod_error bound for nx = 400).
  $B/bin/spmhd -options_file $(dirname $0)/../../options/sod.opts -output_dir $W/sod -quiet > $W/log 2>&1 || { cat $W/log; exit 1; }
  $R $W/sod --profile x -field rho -profile_npts 400 -o $W/sph.csv > /dev/null || fail=1
  $R $W/sod --profile x -field rho -profile_npts 400 -reference sod -o $W/exact.csv > /dev/null || fail=1
  at() { awk -F, -v x=$2 'NR>1 && ($1-x)^2 < 2e-6 {print $2; exit}' $1; }
  absdiff() { awk -v a="$1" -v b="$2" 'BEGIN{d=a-b; print (a=="" ? 1e9 : (d<0?-d:d))}'; }
  check "|exact rho(0.1) - 0.42632|" "$(absdiff "$(at $W/exact.csv 0.1)" 0.42632)" "<" 1e-4
  check "|exact rho(0.25) - 0.26557|" "$(absdiff "$(at $W/exact.csv 0.25)" 0.26557)" "<" 1e-4
  check "L1(SPH profile - exact), |x| < 0.4" "$(paste -d, $W/sph.csv $W/exact.csv | awk -F, 'NR>1 && $1>-0.4 && $1<0.4 {d=$2-$4; e+=d<0?-d:d; n++} END{print e/n}')" "<" 7e-3
  expect_error "reference with a field it lacks" "-reference sod" $R $W/sod --profile x -field vy -reference sod
  ;;
*) echo "unknown test $T"; exit 2 ;;
esac
exit $fail
