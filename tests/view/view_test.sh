#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Tests of log playback and replay on a recorded lockstep run of config/iiwa_6dof_obstacle.yaml
# (tools/launch --isolated --lockstep --log), one case per ctest test:
#   view_test.sh replay|logplayer|html|contacts|keyed|logger
#   replay:    tools/replay --check replays the log with no difference (up to a loss of the logger,
#              if it had one); the same log with one
#              recorded command changed fails, naming that command; a log of another configuration
#              fails with a clear message;
#   logplayer: lcm-logplayer plays the log into a private namespace with dmp-monitor listening:
#              the same goal errors, clearances, contacts and final state as the live run;
#   html:      tools/view --html writes one self-contained page (meshcat and the run inside, no
#              reference to another host); a missing log is refused (exit 2, one line);
#   contacts:  the same run with the field and the whole-arm avoidance off (lambda 0,
#              arm_avoidance.enabled false) runs the arm into the sphere: the viewer
#              draws exactly the links IIWA_STATUS.contact_links names in red, the others orange;
#   logger:    dmp-logger records a 10 kHz stream of 10 000 messages completely and in order, and
#              refuses a file it cannot create (exit 2);
#   keyed:     a run with a key (tools/launch --key): every status and command in the log is
#              signed (nonzero mac), tools/replay --check replays it with no difference (it does
#              not check macs), and lcm-logplayer playing it to a monitor with the key is refused
#              as a replay (stale auth_utime: every status rejected, none used).
# Exits 77 (skipped) when network namespaces are unavailable (tools/netns-run says why).
set -euo pipefail
root="${DMPFIELD_ROOT:?DMPFIELD_ROOT must name the repository}"
export DMPFIELD_BIN="${DMPFIELD_BIN:-$root/build/bin}"
python="$root/.venv/bin/python"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
config="$root/config/iiwa_6dof_obstacle.yaml"
launch_extra=()  # more arguments of tools/launch for record

fail() {
  echo "view_test: FAIL: $*" >&2
  exit 1
}

# record LOG CONFIG: a lockstep closed-loop run with its LCM log; the launch's JSON summary in
# LOG.json.
record() {  # LOG CONFIG [ALLOWED_EXIT_CODE]
  local code=0
  DMPFIELD_RUN_DIR="$work/run-$(basename "$1")" "$root/tools/launch" "$2" --isolated --lockstep \
    --log "$1" "${launch_extra[@]}" >"$1.out" 2>&1 || code=$?
  [ "$code" -ne 77 ] || { cat "$1.out"; exit 77; }
  [ "$code" -eq 0 ] || [ "$code" -eq "${3:-0}" ] ||
    fail "tools/launch $2 exited $code:$(printf '\n'; tail -n 20 "$1.out")"
  tail -n 1 "$1.out" >"$1.json"
  echo "ok: recorded $1: $(wc -c <"$1") bytes"
}

json_value() {  # KEY FILE: the value of "KEY" in a one-line JSON object
  "$python" -c 'import json, sys; print(json.load(open(sys.argv[2]))[sys.argv[1]])' "$1" "$2"
}

case_replay() {
  record "$work/run.lcmlog" "$config"
  local out="$work/replay.out" code=0
  "$root/tools/replay" "$work/run.lcmlog" --config "$config" --check >"$out" || code=$?
  cat "$out"
  # lcm-logger can lose messages under load (UDP); then --check fails for that reason alone and
  # the replay compares the commands before the first loss, which must match exactly.
  if [ "$code" -ne 0 ]; then
    grep -q "the log lost" "$out" || fail "replay --check of the recorded run exited $code"
    echo "note: the log is incomplete, the commands before its first loss are compared"
  fi
  grep -q "largest difference 0 rad/s" "$out" || fail "expected no difference"
  grep -q "no command differs" "$out" || fail "expected no differing command"
  local compared
  compared="$(sed -n 's/.*compared \([0-9]*\) commands.*/\1/p' "$out")"
  [ "$compared" -gt 1000 ] || fail "only $compared commands compared"
  echo "ok: $compared commands replayed with no difference"

  # One recorded command changed by 1e-6 rad/s: --check fails and names it.
  "$python" - "$work/run.lcmlog" "$work/changed.lcmlog" "$root/build/python" <<'PY' >"$work/changed.txt"
import sys
sys.path.insert(0, sys.argv[3])
import lcm
from dmpfield_lcm.dmpfield import iiwa_command_t
source, target = lcm.EventLog(sys.argv[1], "r"), lcm.EventLog(sys.argv[2], "w", overwrite=True)
seen = 0
for event in source:
    data = event.data
    if event.channel == "IIWA_COMMAND":
        seen += 1
        if seen == 800:  # early: before any loss the logger may have had
            command = iiwa_command_t.decode(data)
            velocities = list(command.joint_velocity)
            velocities[2] += 1e-6
            command.joint_velocity = velocities
            data = command.encode()
            print(command.status_utime)
    target.write_event(event.timestamp, event.channel, data)
target.close()
PY
  local changed
  changed="$(cat "$work/changed.txt")"
  code=0
  "$root/tools/replay" "$work/changed.lcmlog" --config "$config" --check >"$out" || code=$?
  cat "$out"
  [ "$code" -eq 1 ] || fail "replay --check of the changed log exited $code, expected 1"
  grep -q "first differing command: .*(status_utime $changed), joint 3" "$out" ||
    fail "the changed command (status_utime $changed, joint 3) is not named"
  echo "ok: the changed command (status_utime $changed) is named"

  # The same log against another configuration (no obstacle): a clear failure.
  code=0
  "$root/tools/replay" "$work/run.lcmlog" --config "$root/config/iiwa_6dof.yaml" --check >"$out" ||
    code=$?
  cat "$out"
  [ "$code" -eq 1 ] || fail "replay with another configuration exited $code, expected 1"
  grep -q "recorded with another configuration" "$out" || fail "no clear message"
  echo "ok: another configuration fails clearly"
}

case_logplayer() {
  record "$work/run.lcmlog" "$config"
  local player=("$root"/.venv/lib/python3*/site-packages/bin/lcm-logplayer)
  # dmp-monitor listens in a fresh namespace while lcm-logplayer plays the log into it.
  # A large receive buffer for the monitor: a loaded machine must not make it drop messages.
  local url='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
  "$root/tools/netns-run" bash -c '
    "$1/dmp-monitor" --timeout 120 --lcm-url "$5" >"$2/monitor.out" 2>"$2/monitor.err" &
    sleep 0.5
    "$3" --speed 1.0 --lcm-url "$5" "$4"
    wait' view-logplayer "$DMPFIELD_BIN" "$work" "${player[0]}" "$work/run.lcmlog" "$url" ||
    fail "lcm-logplayer into dmp-monitor failed:$(cat "$work/monitor.err")"
  tail -n 1 "$work/monitor.out" >"$work/played.json"
  cat "$work/played.json"
  local key live played
  for key in planner_state contacts; do
    live="$(json_value "$key" "$work/run.lcmlog.json")"
    played="$(json_value "$key" "$work/played.json")"
    [ "$live" = "$played" ] || fail "$key: live $live, played back $played"
    echo "ok: $key $played"
  done
  for key in goal_position_error_m goal_orientation_error_rad min_clearance_m min_arm_clearance_m; do
    live="$(json_value "$key" "$work/run.lcmlog.json")"
    played="$(json_value "$key" "$work/played.json")"
    # Equal up to what one message lost over UDP could change (the arm is at rest at the end).
    "$python" -c 'import sys; a, b = map(float, sys.argv[1:]); sys.exit(abs(a - b) > 1e-6 + 1e-3 * abs(a))' \
      "$live" "$played" || fail "$key: live $live, played back $played"
    echo "ok: $key $played"
  done
}

case_html() {
  record "$work/run.lcmlog" "$config"
  "$root/tools/view" --log "$work/run.lcmlog" --html "$work/run.html" --config "$config" |
    tee "$work/view.out"
  [ -s "$work/run.html" ] || fail "no HTML written"
  grep -q "MeshCat.Viewer" "$work/run.html" || fail "the page lacks meshcat's viewer"
  grep -q "set_animation\|handle_command_bytearray" "$work/run.html" || fail "no scene commands"
  if grep -oE "(src|href)=\"(https?:)?//[^\"]*" "$work/run.html" | head -n 3 | grep -q .; then
    fail "the page loads something from another host"
  fi
  echo "ok: $(wc -c <"$work/run.html") bytes, self-contained"
  local code=0
  "$root/tools/view" --log "$work/missing.lcmlog" --html "$work/x.html" 2>"$work/err" || code=$?
  [ "$code" -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -q "no such file" "$work/err" ||
    fail "a missing log: exit $code, $(cat "$work/err")"
  echo "ok: a missing log is refused: $(cat "$work/err")"
}

case_contacts() {
  sed 's/lambda: 20/lambda: 0/; s/^  clearance_radius: .*/&\n  arm_avoidance: {enabled: false}/' \
    "$config" >"$work/no_field.yaml"
  grep -q "lambda: 0" "$work/no_field.yaml" && grep -q "enabled: false" "$work/no_field.yaml" ||
    fail "could not turn the avoidance off"
  record "$work/run.lcmlog" "$work/no_field.yaml" 1
  PYTHONPATH="$root/tools" "$python" - "$work/run.lcmlog" "$root/config/robots/iiwa14.urdf" <<'PY'
import sys
from pathlib import Path

from dmpfield_tools.arm import load_arm
from viewer.frames import read_recording
from viewer.scene import Scene


class Recorder:
    """Keeps the visibility the scene last set per path."""

    def __init__(self):
        self.visible = {}

    def send(self, command):
        data = command.lower()
        if data["type"] == "set_property" and data["property"] == "visible":
            self.visible[data["path"]] = data["value"]


arm = load_arm(Path(sys.argv[2]))
recorder = Recorder()
scene = Scene(recorder, arm, None, None)
scene.draw_static()
touching_frames = 0
bodies = set()
for frame in read_recording(Path(sys.argv[1]), 30.0).frames:
    scene.draw(frame, paths=False)
    if frame.contact_links:
        touching_frames += 1
    for link in arm.links:
        touching = bool(frame.contact_links >> link.body & 1)
        red = recorder.visible[f"/meshcat/arm/{link.name}/touch"]
        orange = recorder.visible.get(f"/meshcat/arm/{link.name}/ok", True)
        if red != touching or orange == touching:
            sys.exit(f"FAIL: t = {frame.utime} us, {link.name}: touching {touching}, red {red}")
        if touching:
            bodies.add(link.name)
if touching_frames == 0:
    sys.exit("FAIL: no frame with a contact")
print(f"ok: {touching_frames} frames with contacts, red links {sorted(bodies)}, all as IIWA_STATUS says")
PY
}

case_keyed() {
  head -c 32 /dev/urandom >"$work/lcm.key"
  chmod 600 "$work/lcm.key"
  launch_extra=(--key "$work/lcm.key")
  record "$work/run.lcmlog" "$config"
  [ "$(json_value messages_rejected "$work/run.lcmlog.json")" = 0 ] || fail "rejections in the run"
  "$python" - "$work/run.lcmlog" "$root/build/python" <<'PY' || fail "unsigned messages in the log"
import sys
sys.path.insert(0, sys.argv[2])
import lcm
from dmpfield_lcm.dmpfield import iiwa_command_t, iiwa_status_t
counts = {"IIWA_STATUS": [0, 0], "IIWA_COMMAND": [0, 0]}
types = {"IIWA_STATUS": iiwa_status_t, "IIWA_COMMAND": iiwa_command_t}
for event in lcm.EventLog(sys.argv[1], "r"):
    if event.channel in types:
        message = types[event.channel].decode(event.data)
        counts[event.channel][any(message.mac) and message.auth_utime > 0] += 1
print(f"signed in the log: {counts} ([unsigned, signed] per channel)")
sys.exit(1 if any(c[0] or c[1] < 1000 for c in counts.values()) else 0)
PY
  local out="$work/replay.out" code=0
  "$root/tools/replay" "$work/run.lcmlog" --config "$config" --check >"$out" || code=$?
  cat "$out"
  if [ "$code" -ne 0 ]; then
    grep -q "the log lost" "$out" || fail "replay --check of the keyed run exited $code"
  fi
  grep -q "largest difference 0 rad/s" "$out" || fail "expected no difference"
  echo "ok: the keyed log replays with no difference"
  # Played back to a monitor with the key: refused as stale (the log is older than 1 s by then).
  sleep 1.5
  local player=("$root"/.venv/lib/python3*/site-packages/bin/lcm-logplayer)
  local url='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
  "$root/tools/netns-run" bash -c '
    "$1/dmp-monitor" --timeout 30 --key "$6" --lcm-url "$5" >"$2/monitor.out" 2>"$2/monitor.err" &
    sleep 0.5
    "$3" --speed 4.0 --lcm-url "$5" "$4"
    wait' view-keyed "$DMPFIELD_BIN" "$work" "${player[0]}" "$work/run.lcmlog" "$url" \
    "$work/lcm.key" || true
  tail -n 1 "$work/monitor.out" >"$work/played.json"
  cat "$work/played.json"
  local statuses rejected
  statuses="$(json_value statuses "$work/played.json")"
  rejected="$(json_value monitor_rejected "$work/played.json")"
  [ "$statuses" = 0 ] || fail "the keyed monitor used $statuses played-back statuses"
  # Those that reached the monitor were refused (loopback multicast may lose some, more under
  # load: no share of the log is required, only that some arrived and none was used).
  [ "$rejected" -gt 0 ] || fail "no played-back message rejected"
  grep -q "stale\|before this host's clock" "$work/monitor.err" || fail "no stale reason logged"
  echo "ok: played back to a keyed monitor: $rejected messages refused, $(grep -m1 'ignored' "$work/monitor.err")"
}

case_logger() {
  # A bus of its own (tools/netns-run): 10 000 messages of a status's size at 10 kHz (a lockstep
  # run sends about 12 000 messages/s, most of them smaller), each carrying its index. dmp-logger
  # must record every one it received, once and in order (the count it prints equals the log's);
  # how many loopback multicast delivered depends on the machine's load and is printed, not
  # asserted (lcm-logger's 30-message queue lost up to a third of them on an idle machine).
  if [ -z "${DMPFIELD_VIEW_NETNS:-}" ]; then
    rm -rf "$work"  # exec drops the EXIT trap; the namespaced run makes its own folder
    DMPFIELD_VIEW_NETNS=1 exec "$root/tools/netns-run" bash "${BASH_SOURCE[0]}" logger
  fi
  local code=0
  "$DMPFIELD_BIN/dmp-logger" --log "$work/missing/x.lcmlog" 2>"$work/bad.err" || code=$?
  [ "$code" -eq 2 ] || fail "dmp-logger with an uncreatable file exited $code, expected 2"
  grep -q "cannot create it" "$work/bad.err" || fail "no reason for the uncreatable file"
  "$DMPFIELD_BIN/dmp-logger" --log "$work/burst.lcmlog" >"$work/logger.out" 2>&1 &
  # Up to 5 s times $DMPFIELD_TEST_TIME_SCALE (tests/test_support.hpp, time_scale).
  local pid=$! waited=0 polls
  polls="$(awk -v s="${DMPFIELD_TEST_TIME_SCALE:-1}" 'BEGIN { printf "%d", 100 * s }')"
  until [ -s "$work/logger.out" ]; do
    [ "$waited" -lt "$polls" ] || fail "dmp-logger printed nothing in $((polls / 20)) s"
    sleep 0.05
    waited=$((waited + 1))
  done
  "$python" - <<'PY'
import struct, time
import lcm
bus = lcm.LCM()
padding = bytes(362)
start = time.monotonic()
for i in range(10000):
    while time.monotonic() < start + i * 1e-4:
        pass
    bus.publish("LOGGER_TEST", struct.pack(">i", i) + padding)
print("sent 10000 messages in %.3f s" % (time.monotonic() - start))
PY
  sleep 0.5
  kill -TERM "$pid"
  code=0
  wait "$pid" || code=$?
  cat "$work/logger.out"
  [ "$code" -eq 0 ] || fail "dmp-logger exited $code after SIGTERM"
  local counted
  counted="$(sed -n 's/^dmp-logger: \([0-9]*\) events.*/\1/p' "$work/logger.out")"
  [ -n "$counted" ] || fail "dmp-logger printed no count of events"
  "$python" - "$work/burst.lcmlog" "$counted" <<'PY' || fail "the log is not what dmp-logger received"
import struct, sys
import lcm
events = list(lcm.EventLog(sys.argv[1], "r"))
indices = [struct.unpack(">i", event.data[:4])[0] for event in events
           if event.channel == "LOGGER_TEST"]
rising = all(a < b for a, b in zip(indices, indices[1:]))
print("logged %d of 10000 sent (%d events counted), each once and in order: %s"
      % (len(indices), int(sys.argv[2]), rising))
sys.exit(0 if indices and rising and len(events) == int(sys.argv[2])
         and all(0 <= i < 10000 for i in indices) else 1)
PY
  echo "ok: dmp-logger recorded every message it received at 10 kHz, once and in order"
}

"case_${1:?expected a case: replay, logplayer, html, contacts, keyed or logger}"
