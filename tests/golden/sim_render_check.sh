#!/usr/bin/env bash
# fixel-sim render checks: the demo at the golden size equals tests/golden/demo_rgb888.ppm
# byte for byte, every format and band height renders, and bad arguments fail cleanly.
#   sim_render_check.sh FIXEL_SIM OUTDIR
set -u
sim=$1; out=$2; pass=0; fail=0
ok()  { pass=$((pass + 1)); echo "ok $1"; }
bad() { fail=$((fail + 1)); echo "not ok $1"; }
if "$sim" render --demo --width 160 --height 120 -o "$out/demo160.ppm" && cmp -s "$out/demo160.ppm" tests/golden/demo_rgb888.ppm; then
    ok demo_equals_golden; else bad demo_equals_golden; fi
if "$sim" render --demo --width 160 --height 120 --bands 7 -o "$out/demo160b.ppm" && cmp -s "$out/demo160b.ppm" tests/golden/demo_rgb888.ppm; then
    ok demo_banded_equals_golden; else bad demo_banded_equals_golden; fi
# --bands 0 is the whole frame in one band, as serve's and play's --band-rows 0 (render refused
# it: "bad value '0' for --bands", status 2)
if "$sim" render --demo --width 160 --height 120 --bands 0 -o "$out/demo160b0.ppm" && cmp -s "$out/demo160b0.ppm" tests/golden/demo_rgb888.ppm; then
    ok render_bands_0_whole_frame; else bad render_bands_0_whole_frame; fi
# --bands and --band-rows are one option in every subcommand (render took only --bands, serve
# and play only --band-rows: "unknown option"), with the same checks under either name
for br in 7 0; do
    "$sim" render --demo --width 160 --height 120 --band-rows $br -o "$out/demo160br.ppm" &&
        cmp -s "$out/demo160br.ppm" tests/golden/demo_rgb888.ppm && ok "render_band_rows_$br" || bad "render_band_rows_$br"
done
for v in 2049 x -1; do
    for opt in --bands --band-rows; do
        "$sim" render --demo $opt $v -o "$out/x.ppm" 2> "$out/br.err"; rc=$?
        [ $rc -eq 2 ] && grep -q -- "^fixel-sim render: bad value '$v' for $opt" "$out/br.err" &&
            ok "render_rejects_${opt}_$v" || { bad "render_rejects_${opt}_$v"; cat "$out/br.err"; }
    done
done
printf '\0' > "$out/nul.stream"
for opt in --band-rows --bands; do
    rm -f "$out/play$opt.ppm"
    "$sim" play "$out/nul.stream" --format mono1 --width 16 --height 10 $opt 9 -o "$out/play$opt.ppm" &&
        [ "$(wc -c < "$out/play$opt.ppm")" -eq $((16 * 10 * 3 + 13)) ] && ok "play_takes_$opt" || bad "play_takes_$opt"
    # bands past FXL_MAX_DIM (2048) are refused as render refuses them (serve and play took
    # any 32-bit count: --band-rows 4294967295 was the whole panel)
    for v in 16x 2049 4294967295; do
        for cmd in "play $out/nul.stream" "serve --pty"; do
            timeout 5 "$sim" $cmd $opt $v > /dev/null 2> "$out/br.err"; rc=$?
            [ $rc -eq 2 ] && grep -q -- "^fixel-sim ${cmd%% *}: bad value '$v' for $opt" "$out/br.err" &&
                ok "${cmd%% *}_checks_${opt}_$v" || { bad "${cmd%% *}_checks_${opt}_$v"; cat "$out/br.err"; }
        done
    done
    "$sim" play "$out/nul.stream" --format mono1 --width 16 --height 10 $opt 2048 -o "$out/play2048.ppm" &&
        cmp -s "$out/play2048.ppm" "$out/play$opt.ppm" && ok "play_${opt}_2048_whole_panel" || bad "play_${opt}_2048_whole_panel"
done
for v in 2049 x; do
    "$sim" render --demo --bands $v -o "$out/x.ppm" 2> "$out/br.err"
    grep -q -- "^fixel-sim render: bad value '$v' for --bands (rows 0..2048)$" "$out/br.err" &&
        ok "render_says_band_range_$v" || { bad "render_says_band_range_$v"; cat "$out/br.err"; }
done
"$sim" render --demo --width 160 --height 120 --bands 2048 -o "$out/demo160b2048.ppm" &&
    cmp -s "$out/demo160b2048.ppm" tests/golden/demo_rgb888.ppm && ok render_bands_2048_whole_frame || bad render_bands_2048_whole_frame
cmp -s "$out/play--bands.ppm" "$out/play--band-rows.ppm" && ok play_bands_same_as_band_rows || bad play_bands_same_as_band_rows
for f in rgb565le rgb565be rgb888 gray8 gray4 mono1; do
    if "$sim" render --scene cube --format $f --width 128 --height 64 --bands 16 -o "$out/cube_$f.ppm" &&
       [ "$(head -c 2 "$out/cube_$f.ppm")" = "P6" ] && [ "$(wc -c < "$out/cube_$f.ppm")" -eq $((128 * 64 * 3 + 14)) ]; then
        ok "format_$f"; else bad "format_$f"; fi
done
"$sim" render --scene nosuch -o "$out/x.ppm" 2>/dev/null; [ $? -eq 2 ] && ok unknown_scene_rejected || bad unknown_scene_rejected
"$sim" render --demo --width 0 -o "$out/x.ppm" 2>/dev/null; [ $? -eq 2 ] && ok bad_width_rejected || bad bad_width_rejected
# numbers are digits only, as serve and play read them (" 16" and "+16" were 16)
for v in 0 " 16" "+16" "16 " "" 99999999999999999999; do
    "$sim" render --demo --width "$v" -o "$out/x.ppm" 2>/dev/null; [ $? -eq 2 ] && ok "render_rejects_width_'$v'" || bad "render_rejects_width_'$v'"
done
# an output that cannot be written is status 4 from every subcommand (render said 1, play 4,
# serve --record 3)
"$sim" render --demo -o /nonexistent/dir/x.ppm 2>/dev/null; [ $? -eq 4 ] && ok unwritable_output_fails || bad unwritable_output_fails
# An output whose write fails part way (here: past a 1 KB file size limit, SIGXFSZ ignored so
# the write returns EFBIG) leaves the older file as it was and no temporary beside it (it was
# written in place: a 1 KB stub was left)
limited() { ulimit -f 1; trap '' XFSZ; exec "$@"; }   # in a subshell: ( limited CMD )
no_tmp() { [ -z "$(find "$out/keep" -name '.*.tmp')" ]; }
printf '\0' > "$out/empty.stream"
rm -rf "$out/keep"; mkdir -p "$out/keep"
printf 'P6\n1 1\n255\nabc' > "$out/keep/r.ppm"; cp "$out/keep/r.ppm" "$out/keep/old.ppm"
( limited "$sim" render --demo -o "$out/keep/r.ppm" ) 2> "$out/keep.err"; rc=$?
[ $rc -eq 4 ] && cmp -s "$out/keep/r.ppm" "$out/keep/old.ppm" && no_tmp && grep -q "cannot write $out/keep/r.ppm: File too large" "$out/keep.err" &&
    ok render_failed_write_keeps_old_file || bad render_failed_write_keeps_old_file
cp "$out/keep/old.ppm" "$out/keep/p.ppm"
( limited "$sim" play "$out/empty.stream" -o "$out/keep/p.ppm" ) 2>/dev/null; rc=$?
[ $rc -eq 4 ] && cmp -s "$out/keep/p.ppm" "$out/keep/old.ppm" && no_tmp &&
    ok play_failed_write_keeps_old_file || bad play_failed_write_keeps_old_file
# ... and one that succeeds replaces it, through a symlink as a plain write would
ln -s r.ppm "$out/keep/link.ppm"
"$sim" render --demo --width 160 --height 120 -o "$out/keep/link.ppm" && [ -L "$out/keep/link.ppm" ] &&
    cmp -s "$out/keep/r.ppm" tests/golden/demo_rgb888.ppm && no_tmp &&
    ok render_replaces_through_symlink || bad render_replaces_through_symlink
# ... also a dangling one: its target is created and the link kept, as the host tool does (the
# link itself was replaced by the file)
ln -s new.ppm "$out/keep/dangling.ppm"
"$sim" render --demo --width 160 --height 120 -o "$out/keep/dangling.ppm" && [ -L "$out/keep/dangling.ppm" ] &&
    cmp -s "$out/keep/new.ppm" tests/golden/demo_rgb888.ppm && no_tmp &&
    ok render_writes_through_dangling_symlink || bad render_writes_through_dangling_symlink
# a symlink loop is refused, as fopen and the host tool refuse it (the link was replaced)
ln -s loop.ppm "$out/keep/loop.ppm"
"$sim" render --demo -o "$out/keep/loop.ppm" 2>/dev/null; rc=$?
[ $rc -eq 4 ] && [ -L "$out/keep/loop.ppm" ] && no_tmp && ok render_refuses_symlink_loop || bad render_refuses_symlink_loop
# a file replaced keeps its permission bits (it got 0666 less the umask)
chmod 600 "$out/keep/r.ppm"
"$sim" render --demo --width 160 --height 120 -o "$out/keep/r.ppm" && [ "$(stat -c %a "$out/keep/r.ppm")" = 600 ] &&
    ok render_keeps_file_mode || bad render_keeps_file_mode
# render --help is a request, not a mistake (it was 'missing value or unknown option', status 2)
"$sim" render --help 2> "$out/help.err"; [ $? -eq 0 ] && grep -q "^usage: fixel-sim render" "$out/help.err" &&
    ! grep -q "unknown option" "$out/help.err" && ok render_help || bad render_help
# Each subcommand's --help prints exactly the options it parses: every option its help shows is
# parsed, and every option in sim/*.c that it parses is in its help (play's help listed serve's
# options, serve parsed play's -o and STREAM and ignored them, render hid --output). Parsed means
# not refused as unknown or as another subcommand's: "OPT 1" with no scene, STREAM or link goes
# no further than the argument checks (timeout: should serve start after all).
help_opts() { grep -oE -- '(^|[][ ,(|])(-o\b|--[a-z][a-z0-9-]*)' "$1" | sed 's/^[^-]*//' | grep -vx -- --help | sort -u; }
src_opts=$(grep -ohE -- '"(-o|--[a-z][a-z0-9-]*)"' sim/*.c | tr -d '"' | grep -vx -- --help | sort -u)
parses() { timeout 5 "$sim" "$1" "$2" 1 2>&1 > /dev/null |
    grep -qE -- "unknown option '?$2'?|$2: missing value or unknown option|$2 is a (serve|play) option" && return 1
    return 0; }
for cmd in render serve play; do
    "$sim" $cmd --help 2> "$out/help_$cmd.txt"; help_opts "$out/help_$cmd.txt" > "$out/help_$cmd.opts"
    drift=""
    for o in $( (cat "$out/help_$cmd.opts"; echo "$src_opts") | sort -u); do
        shown=0; grep -qx -- "$o" "$out/help_$cmd.opts" && shown=1
        parsed=0; parses $cmd "$o" && parsed=1
        [ $shown -eq $parsed ] || drift="$drift $o(help $shown, parsed $parsed)"
    done
    [ -s "$out/help_$cmd.opts" ] && [ -z "$drift" ] && ok "${cmd}_help_matches_parser" ||
        { bad "${cmd}_help_matches_parser"; echo "#$drift"; }
done
# an unknown option is named as one, also as the last argument (it was "--bogus needs a value")
for args in "play $out/empty.stream" "serve --pty"; do
    timeout 5 "$sim" $args --bogus > /dev/null 2> "$out/bogus.err"; rc=$?
    [ $rc -eq 2 ] && grep -q "^fixel-sim ${args%% *}: unknown option --bogus" "$out/bogus.err" &&
        ok "${args%% *}_unknown_last_option" || bad "${args%% *}_unknown_last_option"
done
# an option's value that starts with '-' is the next option, the value left out: refused by
# name, nothing written (render -o --width 64 wrote a file named "--width"; serve --record
# --flash F served on, recording into "--flash")
sim_abs=$(cd "$(dirname "$sim")" && pwd)/$(basename "$sim")
rm -rf "$out/dash"; mkdir -p "$out/dash"
# each case: the option whose value is left out, then the command line
for c in "-o render --demo -o --width 64" "--output render --demo --output -x" \
         "--scene render --demo --scene --demo" "-o play $out/empty.stream -o --width 16" \
         "--out render $out/empty.stream --out --height 8" "--record serve --pty --record --flash f.flash" \
         "--tcp serve --tcp --pty" "--width render --demo --width --height 8"; do
    opt=${c%% *}; args=${c#* }; cmd=${args%% *}
    ( cd "$out/dash" && timeout 5 "$sim_abs" $args > /dev/null 2> ../dash.err ); rc=$?
    [ $rc -eq 2 ] && [ -z "$(ls -A "$out/dash")" ] && grep -q -- "^fixel-sim $cmd: $opt needs a [a-z]*, and '-" "$out/dash.err" &&
        ok "dash_value_refused ${args// /_}" || { bad "dash_value_refused ${args// /_}"; cat "$out/dash.err"; }
    rm -rf "$out/dash"; mkdir -p "$out/dash"
done
# an empty value is refused by name as a bad argument, status 2, nothing written (-o '' was
# "cannot write : No such file or directory", status 4, as if the disk had failed)
for c in "-o render --demo -o ''" "--output render --demo --output ''" "-o play $out/empty.stream -o ''" \
         "--out render $out/empty.stream --out ''" "--record serve --pty --record ''" \
         "--flash serve --pty --flash ''" "--tcp serve --tcp ''"; do
    opt=${c%% *}; args=${c#* }; cmd=${args%% *}
    ( cd "$out/dash" && eval "timeout 5 \"\$sim_abs\" $args" > /dev/null 2> ../dash.err ); rc=$?
    [ $rc -eq 2 ] && [ -z "$(ls -A "$out/dash")" ] && grep -q -- "^fixel-sim $cmd: $opt needs a value, not an empty word" "$out/dash.err" &&
        ok "empty_value_refused ${args// /_}" || { bad "empty_value_refused ${args// /_}"; cat "$out/dash.err"; }
    rm -rf "$out/dash"; mkdir -p "$out/dash"
done
# -o - is standard output (it was refused as an option): the image alone goes there, render's
# --stats to stderr, from render and play (render STREAM) alike
"$sim" render --demo --width 160 --height 120 --stats -o - > "$out/stdout.ppm" 2> "$out/stdout.err" &&
    cmp -s "$out/stdout.ppm" tests/golden/demo_rgb888.ppm && grep -q "^scene demo 160x120" "$out/stdout.err" &&
    ok render_output_to_stdout || { bad render_output_to_stdout; cat "$out/stdout.err"; }
for opt in -o --out --output; do
    rm -f "$out/stdout.ppm"
    "$sim" render "$out/empty.stream" --width 16 --height 8 $opt - 2> /dev/null | cat > "$out/stdout.ppm" &&
        "$sim" play "$out/empty.stream" --width 16 --height 8 -o "$out/file8.ppm" &&
        cmp -s "$out/stdout.ppm" "$out/file8.ppm" && ok "play_output_to_stdout_$opt" || bad "play_output_to_stdout_$opt"
done
# --stats that cannot be written to standard output is status 4, named (it was status 0, and
# stats.txt of --stats > stats.txt empty on a full disk)
"$sim" render --demo --stats -o "$out/stats.ppm" > /dev/full 2> "$out/stats.err"; rc=$?
[ $rc -eq 4 ] && grep -q "cannot write --stats to standard output: No space left on device" "$out/stats.err" &&
    ok render_stats_write_error || { bad render_stats_write_error; cat "$out/stats.err"; }
# ... a write error there is status 4, named, and a terminal is refused before anything is
# drawn or read, status 2, as fixel render --record - refuses it
for cmd in "render --demo" "play $out/empty.stream"; do
    "$sim" $cmd -o - > /dev/full 2> "$out/stdout.err"; rc=$?
    [ $rc -eq 4 ] && grep -q "cannot write standard output: No space left on device" "$out/stdout.err" &&
        ok "${cmd%% *}_stdout_write_error" || { bad "${cmd%% *}_stdout_write_error"; cat "$out/stdout.err"; }
    command -v script > /dev/null || { echo "# skip ${cmd%% *}_stdout_terminal_refused: no script(1)"; continue; }
    script -qec "$sim $cmd -o -" /dev/null > "$out/tty.out" 2>&1; rc=$?
    [ $rc -eq 2 ] && grep -q "^fixel-sim ${cmd%% *}: -o -: standard output is a terminal" "$out/tty.out" &&
        [ "$(grep -c . "$out/tty.out")" -eq 1 ] &&
        ok "${cmd%% *}_stdout_terminal_refused" || { bad "${cmd%% *}_stdout_terminal_refused"; cat "$out/tty.out"; }
done
# only the image takes "-": serve's recording shares stdout with the pty's path
timeout 5 "$sim" serve --pty --record - > /dev/null 2> "$out/stdout.err"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--record needs a value" "$out/stdout.err" && ok serve_record_dash_refused || bad serve_record_dash_refused
# ... while a file whose name starts with '-' goes as ./-NAME
( cd "$out/dash" && "$sim_abs" render --demo --width 8 --height 8 -o ./-x.ppm ) && [ -s "$out/dash/-x.ppm" ] &&
    ok dash_file_as_dot_slash || bad dash_file_as_dot_slash
# render, serve and play take the same format names, and an unknown one is named (render
# refused rgb565, serve's and play's name for rgb565le; play said "fixel-sim: unknown --format")
"$sim" render --scene cube --format rgb565 --width 128 --height 64 -o "$out/f565.ppm" 2>/dev/null &&
    cmp -s "$out/f565.ppm" "$out/cube_rgb565le.ppm" && ok render_format_rgb565 || bad render_format_rgb565
for cmd in "render --demo" "play $out/empty.stream" "serve --pty"; do
    timeout 5 "$sim" $cmd --format rgb656 -o "$out/x.ppm" > /dev/null 2> "$out/fmt.err"; rc=$?
    [ $rc -eq 2 ] && grep -q "^fixel-sim ${cmd%% *}: unknown or disabled format 'rgb656'" "$out/fmt.err" &&
        ok "${cmd%% *}_names_unknown_format" || bad "${cmd%% *}_names_unknown_format"
done
# serve refuses a STREAM, which it ignored (it served on)
timeout 5 "$sim" serve --pty "$out/empty.stream" > /dev/null 2> "$out/serve_stream.err"
[ $? -eq 2 ] && grep -q "unexpected $out/empty.stream" "$out/serve_stream.err" && ok serve_refuses_stream || bad serve_refuses_stream
# render STREAM takes render's --output too (it was an unknown option of play)
"$sim" render "$out/empty.stream" --width 8 --height 8 --output "$out/o8.ppm" 2>/dev/null && [ "$(wc -c < "$out/o8.ppm")" -eq $((8 * 8 * 3 + 11)) ] &&
    ok render_stream_output_option || bad render_stream_output_option
# render's help shows its STREAM form, as fixel-sim --help does
grep -q "^usage: fixel-sim render (--demo" "$out/help_render.txt" && grep -q "fixel-sim render STREAM" "$out/help_render.txt" &&
    ok render_help_shows_stream_form || bad render_help_shows_stream_form
"$sim" nosuchcommand 2>/dev/null; [ $? -eq 2 ] && ok unknown_command_rejected || bad unknown_command_rejected
# render STREAM (play): the panel options of serve
if "$sim" render "$out/empty.stream" --format mono1 --width 16 --height 10 --band-rows 9 -o "$out/play_mono1.ppm" &&
   [ "$(wc -c < "$out/play_mono1.ppm")" -eq $((16 * 10 * 3 + 13)) ]; then
    ok play_mono1_band_rows_rounded; else bad play_mono1_band_rows_rounded; fi
for br in 0 10; do
    "$sim" play "$out/empty.stream" --width 16 --height 10 --band-rows $br -o "$out/play_br$br.ppm" 2>/dev/null
done
cmp -s "$out/play_br0.ppm" "$out/play_br10.ppm" && ok play_band_rows_0_whole_panel || bad play_band_rows_0_whole_panel
for opt in "--width 4294967297" "--width 16x" "--height -1" "--max-payload 65792" \
           "--max-payload 70000" "--mesh-bytes ''" "--mesh-bytes 4294967295" "--mesh-bytes 1073741825"; do
    eval "\"\$sim\" render \"\$out/empty.stream\" $opt -o \"\$out/x.ppm\"" 2>/dev/null
    [ $? -eq 2 ] && ok "play_rejects ${opt// /_}" || bad "play_rejects ${opt// /_}"
done
for opt in "--rxbuf -1" "--rxbuf 0" "--rxbuf 16777217" "--rate 1e3"; do
    eval "timeout 5 \"\$sim\" serve --pty $opt" > /dev/null 2>&1
    [ $? -eq 2 ] && ok "serve_rejects ${opt// /_}" || bad "serve_rejects ${opt// /_}"
done
# play (and render STREAM) refuses serve's link options, which it ignored: play --drop-every 3
# injected no fault; its help lists only what it uses
for opt in --pty "--tcp 127.0.0.1:1" "--rxbuf 8192" "--rate 1000" "--delay-us 5" "--flip-every 3" \
           "--drop-every 3" "--reset-after 2" "--record $out/p.fxs" "--flash $out/p.flash"; do
    for cmd in play render; do
        "$sim" $cmd "$out/empty.stream" $opt -o "$out/x.ppm" 2> "$out/so.err"; rc=$?
        [ $rc -eq 2 ] && grep -q -- "^fixel-sim $cmd: ${opt%% *} is a serve option" "$out/so.err" &&
            ok "${cmd}_refuses ${opt%% *}" || bad "${cmd}_refuses ${opt%% *}"
    done
done
"$sim" play --help 2> "$out/help.err"
"$sim" render "$out/empty.stream" --help 2> "$out/help2.err"
[ $? -eq 0 ] && grep -q "^usage: fixel-sim play STREAM" "$out/help.err" && cmp -s "$out/help.err" "$out/help2.err" &&
    ! grep -qE -- "--(pty|tcp|rxbuf|rate|delay-us|flip-every|drop-every|reset-after|record|flash)|SIGUSR1" "$out/help.err" &&
    ok play_help_lists_play_options || bad play_help_lists_play_options
"$sim" render "$out/empty.stream" -o /dev/full 2> "$out/full.err"
[ $? -eq 4 ] && grep -q "cannot write /dev/full" "$out/full.err" && ok play_write_error_named || bad play_write_error_named
# a stream with a failed request (a frame longer than the receive buffer): the count comes
# first and the write error, the reason for status 4, last (the count came after it)
{ head -c 10000 /dev/zero | tr '\0' '\1'; printf '\0'; } > "$out/oversize.stream"
"$sim" play "$out/oversize.stream" -o /dev/full 2> "$out/full.err"; rc=$?
[ $rc -eq 4 ] && head -n 1 "$out/full.err" | grep -q "^fixel-sim play: 1 request(s) of the stream failed (last: frame longer" &&
    tail -n 1 "$out/full.err" | grep -q "cannot write /dev/full" && [ "$(wc -l < "$out/full.err")" -eq 2 ] &&
    ok play_write_error_last || { bad play_write_error_last; cat "$out/full.err"; }
"$sim" play "$out/oversize.stream" -o "$out/x.ppm" 2> "$out/full.err"; rc=$?
[ $rc -eq 0 ] && grep -q "1 request(s) of the stream failed" "$out/full.err" && [ "$(wc -l < "$out/full.err")" -eq 1 ] &&
    ok play_failed_requests_counted || { bad play_failed_requests_counted; cat "$out/full.err"; }
# STREAM - is standard input, through a pipe too (it was "unknown option -"): the same image
# and the same count of failed requests as the file gives
"$sim" play "$out/oversize.stream" --width 16 --height 8 -o "$out/file.ppm" 2> /dev/null
for cmd in play render; do
    rm -f "$out/pipe.ppm"
    cat "$out/oversize.stream" | "$sim" $cmd - --width 16 --height 8 -o "$out/pipe.ppm" 2> "$out/pipe.err"; rc=$?
    [ $rc -eq 0 ] && cmp -s "$out/pipe.ppm" "$out/file.ppm" && grep -q "^fixel-sim $cmd: 1 request(s) of the stream failed" "$out/pipe.err" &&
        ok "${cmd}_stream_from_stdin_pipe" || { bad "${cmd}_stream_from_stdin_pipe"; cat "$out/pipe.err"; }
done
"$sim" play - -o "$out/x.ppm" < "$out" 2> "$out/pipe.err"; rc=$?
[ $rc -eq 2 ] && grep -q "^fixel-sim play: cannot read standard input: Is a directory" "$out/pipe.err" &&
    ok play_stdin_read_error_named || { bad play_stdin_read_error_named; cat "$out/pipe.err"; }
# an empty stream was played as a blank frame with status 0 (a pipeline whose recorder wrote
# nothing looked like it worked): it is refused, status 2, from a pipe and from a file
for cmd in play render; do
    : > "$out/zero.stream"
    rm -f "$out/empty.ppm"
    printf '' | "$sim" $cmd - -o "$out/empty.ppm" 2> "$out/pipe.err"; rc=$?
    "$sim" $cmd "$out/zero.stream" -o "$out/empty.ppm" 2>> "$out/pipe.err"; rc2=$?
    [ $rc -eq 2 ] && [ $rc2 -eq 2 ] && [ ! -e "$out/empty.ppm" ] &&
        grep -q "^fixel-sim $cmd: standard input is empty: no stream to play" "$out/pipe.err" &&
        grep -q "^fixel-sim $cmd: .*zero.stream is empty: no stream to play" "$out/pipe.err" &&
        ok "${cmd}_empty_stream_refused" || { bad "${cmd}_empty_stream_refused"; cat "$out/pipe.err"; }
done
timeout 5 "$sim" serve --pty - > /dev/null 2> "$out/pipe.err"
[ $? -eq 2 ] && grep -q "unexpected -" "$out/pipe.err" && ok serve_refuses_stdin_stream || bad serve_refuses_stdin_stream
mkdir -p "$out/dir.stream"
"$sim" render "$out/dir.stream" -o "$out/x.ppm" 2> "$out/dir.err"; [ $? -eq 2 ] &&
    grep -q "^fixel-sim render: cannot read $out/dir.stream: Is a directory" "$out/dir.err" &&
    ok play_unreadable_stream_fails || bad play_unreadable_stream_fails
# a missing stream is named with the command (it was perror's bare "FILE: No such file ..."),
# before the device memory is allocated: under a 512 MB address-space limit a 1 GiB mesh store
# was "out of memory", status 3 (only where the binary runs under such a limit: not a
# sanitizer build, which reserves its shadow memory up front)
rm -f "$out/missing.stream"
"$sim" play "$out/missing.stream" -o "$out/x.ppm" 2> "$out/missing.err"; rc=$?
[ $rc -eq 2 ] && grep -q "^fixel-sim play: cannot read $out/missing.stream: No such file or directory" "$out/missing.err" &&
    ok play_missing_stream_named || { bad play_missing_stream_named; cat "$out/missing.err"; }
if ( ulimit -v 524288; "$sim" --help ) > /dev/null 2>&1; then
    ( ulimit -v 524288; "$sim" play "$out/missing.stream" --mesh-bytes 1073741824 -o "$out/x.ppm" ) 2> "$out/missing.err"; rc=$?
    [ $rc -eq 2 ] && grep -q "^fixel-sim play: cannot read" "$out/missing.err" &&
        ok play_opens_stream_before_memory || { bad play_opens_stream_before_memory; cat "$out/missing.err"; }
fi
# serve --tcp HOST:PORT: a port that is not 1..65535 is refused, not bound as another
for port in abc 0 99999 80x; do
    timeout 5 "$sim" serve --tcp "127.0.0.1:$port" > /dev/null 2>&1
    [ $? -eq 2 ] && ok "serve_rejects_port_$port" || bad "serve_rejects_port_$port"
done
# ... and any malformed HOST:PORT is a bad argument (status 2) named with its value: an address
# that was not IPv4 was "fixel-sim: bad address 256.1.1.1", status 3 (the board not set up)
for spec in 256.1.1.1:80 localhost:80 1.2.3:80 127.0.0.1 127.0.0.1: :80 127.0.0.1:65536 127.0.0.1:0 \
            127.0.0.1:http "$(printf '%0200d' 1):80"; do
    timeout 5 "$sim" serve --tcp "$spec" > /dev/null 2> "$out/tcp.err"; rc=$?
    [ $rc -eq 2 ] && grep -qF -- "fixel-sim serve: bad value '$spec' for --tcp" "$out/tcp.err" &&
        ok "serve_rejects_tcp_${spec:0:24}" || { bad "serve_rejects_tcp_${spec:0:24}"; cat "$out/tcp.err"; }
done
# serve on a pty or on TCP: both at once is refused (it served the pty and ignored --tcp)
timeout 5 "$sim" serve --pty --tcp 127.0.0.1:1 > /dev/null 2> "$out/both.err"
[ $? -eq 2 ] && grep -q -- "--pty or --tcp, not both" "$out/both.err" && ok serve_pty_and_tcp_refused || bad serve_pty_and_tcp_refused
# serve --record FILE: a recording that cannot be written stops the simulator with status 4
# and names the file (it served on, the recording silently short)
# The waits are bounds, not delays (each loop ends as soon as its condition holds): 20 s, for
# a sanitizer build on a loaded machine.
# record.out is emptied before serve starts: the background job's own redirection may run after
# the first look at the file, which then found the previous serve's pty and wrote there.
serve_bg() { : > "$out/record.out"; "$@" > "$out/record.out" 2> "$out/record.err" & pid=$!
    for _ in $(seq 200); do [ -s "$out/record.out" ] && break; sleep 0.1; done
    slave=$(head -n 1 "$out/record.out"); }
wait_gone() { for _ in $(seq 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill "$pid" 2>/dev/null; wait "$pid"; rc=$?; }
serve_bg "$sim" serve --pty --record /dev/full
[ -c "$slave" ] && printf 'abc\0' > "$slave"
wait_gone
[ "$rc" -eq 4 ] && grep -q -- "--record /dev/full: No space left" "$out/record.err" &&
    ok serve_record_write_error_stops || bad serve_record_write_error_stops
timeout 5 "$sim" serve --pty --record /nonexistent/dir/s.fxs > /dev/null 2>&1
[ $? -eq 4 ] && ok serve_record_unwritable_fails || bad serve_record_unwritable_fails
# a recording cut by a failed write leaves the older one as it was (it was truncated when
# serve started); a complete one replaces it when serve stops
printf 'old stream\0' > "$out/keep/s.fxs"; cp "$out/keep/s.fxs" "$out/keep/old.fxs"
serve_bg limited "$sim" serve --pty --record "$out/keep/s.fxs"
cmp -s "$out/keep/s.fxs" "$out/keep/old.fxs" && same_while_serving=1 || same_while_serving=0
[ -c "$slave" ] && head -c 3000 /dev/zero 2>/dev/null > "$slave"
wait_gone
[ "$rc" -eq 4 ] && [ $same_while_serving -eq 1 ] && cmp -s "$out/keep/s.fxs" "$out/keep/old.fxs" && no_tmp &&
    grep -q -- "--record $out/keep/s.fxs: File too large" "$out/record.err" &&
    ok serve_record_failed_write_keeps_old_file || bad serve_record_failed_write_keeps_old_file
serve_bg "$sim" serve --pty --record "$out/keep/s.fxs"
[ -c "$slave" ] && printf 'abc\0' > "$slave"
# stopped once the 4 bytes are in the temporary recording (flushed as they are read): a fixed
# sleep stopped a slow serve before it had read them
for _ in $(seq 200); do
    [ "$(cat "$out"/keep/.s.fxs.*.tmp 2>/dev/null | wc -c)" -ge 4 ] && break; sleep 0.1; done
kill "$pid" 2>/dev/null; wait "$pid"; rc=$?
printf 'abc\0' > "$out/keep/abc.fxs"
[ "$rc" -eq 0 ] && cmp -s "$out/keep/s.fxs" "$out/keep/abc.fxs" && no_tmp &&
    ok serve_record_replaced_when_serve_stops || bad serve_record_replaced_when_serve_stops
# serve --tcp on a port another serve listens on: status 3, named, and nothing left behind
# (the failed open kept its socket; tests/unit/test_sim_link.c counts the descriptors)
tcp_port=$((20000 + $$ % 20000))
serve_bg "$sim" serve --tcp "127.0.0.1:$tcp_port"
if [ "$slave" = "socket://127.0.0.1:$tcp_port" ]; then
    timeout 5 "$sim" serve --tcp "127.0.0.1:$tcp_port" > /dev/null 2> "$out/inuse.err"; rc=$?
    [ $rc -eq 3 ] && grep -q "fixel-sim: tcp: Address already in use" "$out/inuse.err" &&
        ok serve_tcp_port_in_use_fails || { bad serve_tcp_port_in_use_fails; cat "$out/inuse.err"; }
else
    echo "# skip serve_tcp_port_in_use_fails: port $tcp_port not free"
fi
kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
# SIGUSR1 resets the device each time it comes (signal() installed the handler for one
# delivery, and the second SIGUSR1 killed the simulator)
serve_bg "$sim" serve --pty
for k in 1 2 3; do
    kill -USR1 "$pid" 2>/dev/null
    for _ in $(seq 200); do [ "$(grep -c 'device reset' "$out/record.err")" -ge "$k" ] && break; sleep 0.1; done
done
resets=$(grep -c 'device reset' "$out/record.err"); alive=0; kill -0 "$pid" 2>/dev/null && alive=1
kill "$pid" 2>/dev/null; wait "$pid"; rc=$?
[ "$resets" -eq 3 ] && [ $alive -eq 1 ] && [ "$rc" -eq 0 ] && ok serve_usr1_resets_every_time || bad serve_usr1_resets_every_time
# the power-cut hook takes a plain count (3x was read as 3, junk as "never")
FIXEL_SIM_FLASH_CUT=3x timeout 5 "$sim" serve --pty --flash "$out/cut.flash" > /dev/null 2> "$out/cut.err"
[ $? -eq 3 ] && grep -q "FIXEL_SIM_FLASH_CUT=3x is not" "$out/cut.err" && ok flash_cut_checked || bad flash_cut_checked
# a flash file whose first write fails part way (a full disk, here a 1 KB size limit) is taken
# back to what it was, none or empty, and the reason named: a 1 KB stub was left, and every
# later start refused it ("flash file ... is 1024 bytes, expected 125952")
rm -f "$out/keep/new.flash"; : > "$out/keep/empty.flash"
for fl in new empty; do
    ( limited "$sim" serve --pty --flash "$out/keep/$fl.flash" ) > /dev/null 2> "$out/flash.err"; rc=$?
    left=absent; [ -e "$out/keep/$fl.flash" ] && left=$(wc -c < "$out/keep/$fl.flash")
    want=absent; [ $fl = empty ] && want=0
    [ $rc -eq 3 ] && [ "$left" = "$want" ] &&
        grep -q "cannot write flash file $out/keep/$fl.flash: File too large" "$out/flash.err" &&
        ok "flash_${fl}_failed_create_undone" || { bad "flash_${fl}_failed_create_undone"; echo "# left $left"; cat "$out/flash.err"; }
done
serve_bg "$sim" serve --pty --flash "$out/keep/empty.flash"
started=0; [ -c "$slave" ] && started=1
kill "$pid" 2>/dev/null; wait "$pid"
[ $started -eq 1 ] && [ "$(wc -c < "$out/keep/empty.flash")" -eq $((1024 * 123)) ] &&
    ok flash_created_after_failed_create || { bad flash_created_after_failed_create; cat "$out/record.err"; }
echo "sim-render: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
