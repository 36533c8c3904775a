#!/usr/bin/env bash
# The paper's Moving Object experiment (Fonooni et al., ICAART 2012, section 5), end to end,
# through the semnet CLI only:
#
#   1. simulate the history (a tour of every room, the box absent) and the demonstration
#      (drive to the blue box, grasp it, push it into the storage room);
#   2. record both as sessions and learn the Moving Object context; then the second behaviour,
#      fetch_ball (the red ball from the bed room to the kitchen), into the same network;
#      and the same two runs as ROS 2 bags (simulate --format ros2): learned from the bags,
#      the context equals the one learned from the JSON logs;
#   3. simulate and perform the test situations (blue box, red box, blue ball, red ball,
#      red alone, ball alone, no object) with a different seed than the demonstration;
#      and run the red ball in closed loop (semnet perform --sim: PSL drives the robot);
#      and the blue box again live (simulate --serve in one process, perform --live --drive
#      in another, over the Foxglove WebSocket protocol on 127.0.0.1: the same outcome);
#   4. re-learn with energy 1..6 and perform the red ball again (degree of generalisation);
#   5. draw the paper's Figures 2-4 with `semnet show`;
#   6. write the report (report.py) and check the targets: exit 1 when one fails.
#
# Every learn above runs the paper's test (`--test paper`, with Holm's correction) to
# reproduce Table 1. Beside it, the same sessions are learned with semnet's default
# (`--test effective`, docs/learning.md) into network-default.yaml and the test
# situations performed on it; the report shows both.
#
# Sampling: the paper has n_H = 40 and n_L = 60 samples. A tour of four rooms cannot be
# driven in 4 s, so the sessions are sampled at RATE = 1 Hz (the sensors still run at
# 10 Hz; each sample pools the reads of its second). `simulate --duration D` logs messages
# at 0, 0.1, ..., D - 0.1 s; sampling puts samples at 0, 1, ... up to the first one at or
# after the last message, i.e. at 0..D s: D = 39 gives 40 samples, D = 59 gives 60.
#
# Environment: SEED (default 0), OUT (intermediate files, default out/moving_object),
# REPORT (default report), SEMNET (the CLI, default semnet from PATH).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

SEED="${SEED:-0}"
TEST_SEED=$((SEED + 1))
RATE="${RATE:-1}"
OUT="${OUT:-out/moving_object}"
REPORT="${REPORT:-report}"
SEMNET="${SEMNET:-semnet}"
PYTHON="${PYTHON:-python}"
WORLD=demos/moving_object/world.yaml
ONT=ontologies/apartment.yaml
HISTORY_S=39   # -> 40 samples at 1 Hz
DEMO_S=59      # -> 60 samples at 1 Hz
CL_DEMOS="${CL_DEMOS:-4}"  # demonstrations per behaviour for the closed loop
FETCH_S=49     # the fetch-ball tutor is done after about 39 s
SITUATIONS=(blue-box red-box blue-ball red-ball red-only ball-only no-object)

rm -rf "$OUT" "$REPORT"
mkdir -p "$OUT/raw" "$OUT/perform" "$OUT/energy" "$REPORT"

step() { printf '\n== %s\n' "$*" >&2; }

# Independent runs go in parallel, JOBS at a time (default: one per core); the outputs do
# not depend on the order, so they are byte-identical to a run with JOBS=1.
JOBS="${JOBS:-$(nproc 2>/dev/null || echo 1)}"
running=0
spawn() {  # run "$@" in the background; a failure stops the demo (set -e on wait)
    while ((running >= JOBS)); do
        wait -n
        running=$((running - 1))
    done
    "$@" &
    running=$((running + 1))
}
join() {
    while ((running > 0)); do
        wait -n
        running=$((running - 1))
    done
}

paper_sessions() {
    step "1. simulate the history and the demonstration (seed $SEED)"
    $SEMNET simulate --world "$WORLD" --script explore --seed "$SEED" --duration "$HISTORY_S" \
        --out "$OUT/raw/history.mcap" --json > "$OUT/raw/history.json"
    $SEMNET simulate --world "$WORLD" --script moving-object --situation blue-box --seed "$SEED" --duration "$DEMO_S" \
        --out "$OUT/raw/demonstration.mcap" --json > "$OUT/raw/demonstration.json"

    step "2. record the sessions at $RATE Hz and learn"
    $SEMNET record-history --ontology "$ONT" --rate "$RATE" --input "$OUT/raw/history.mcap" --out "$OUT/history.mcap"
    $SEMNET record-demo --ontology "$ONT" --rate "$RATE" --behavior moving_object \
        --input "$OUT/raw/demonstration.mcap" --out "$OUT/demonstration.mcap"
    $SEMNET learn --test paper --ontology "$ONT" --history "$OUT/history.mcap" --demo "$OUT/demonstration.mcap" \
        --out "$OUT/network.yaml" --replace > "$OUT/learn.txt"
    cat "$OUT/learn.txt" >&2

    step "2b. the second behaviour: fetch the red ball from the bed room to the kitchen (seed $SEED)"
    $SEMNET simulate --world "$WORLD" --script fetch-ball --situation ball-in-bed-room --seed "$SEED" \
        --duration "$FETCH_S" --out "$OUT/raw/fetch-ball.mcap" --json > "$OUT/raw/fetch-ball.json"
    $SEMNET record-demo --ontology "$ONT" --rate "$RATE" --behavior fetch_ball \
        --input "$OUT/raw/fetch-ball.mcap" --out "$OUT/fetch-ball.mcap"
    $SEMNET learn --test paper --ontology "$ONT" --history "$OUT/history.mcap" --demo "$OUT/fetch-ball.mcap" \
        --out "$OUT/network.yaml" > "$OUT/learn-fetch-ball.txt"
}

ros2_leg() {
    step "2c. the same runs as ROS 2 bags (rosbag2, MCAP storage, standard types): record and learn from them"
    # The bags hold what a ROS 2 robot publishes: /rfid std_msgs/String (TAG:RSSI items, the
    # strengths in dBm), /cmd_vel Twist, /gripper String, /scan LaserScan, /odom Odometry. The
    # network learned from them must equal the one learned from the JSON logs of the same runs
    # (step 2's sessions are those logs' at the same rate): report.py checks it.
    mkdir -p "$OUT/ros2"
    $SEMNET simulate --world "$WORLD" --script explore --seed "$SEED" --duration "$HISTORY_S" \
        --format ros2 --out "$OUT/ros2/history-bag" > /dev/null
    $SEMNET simulate --world "$WORLD" --script moving-object --situation blue-box --seed "$SEED" --duration "$DEMO_S" \
        --format ros2 --out "$OUT/ros2/demonstration-bag" > /dev/null
    $SEMNET inspect "$OUT/ros2/demonstration-bag" >&2
    $SEMNET record-history --ontology "$ONT" --rate "$RATE" --input "$OUT/ros2/history-bag" \
        --out "$OUT/ros2/history.mcap"
    $SEMNET record-demo --ontology "$ONT" --rate "$RATE" --behavior moving_object \
        --input "$OUT/ros2/demonstration-bag" --out "$OUT/ros2/demonstration.mcap"
    $SEMNET learn --test paper --ontology "$ONT" --history "$OUT/ros2/history.mcap" --demo "$OUT/ros2/demonstration.mcap" \
        --out "$OUT/ros2/network.yaml" --replace > /dev/null
    $SEMNET record-history --ontology "$ONT" --rate "$RATE" --input "$OUT/raw/history.mcap" \
        --out "$OUT/ros2/history-json.mcap" 2> /dev/null
    $SEMNET record-demo --ontology "$ONT" --rate "$RATE" --behavior moving_object \
        --input "$OUT/raw/demonstration.mcap" --out "$OUT/ros2/demonstration-json.mcap" 2> /dev/null
    $SEMNET learn --test paper --ontology "$ONT" --history "$OUT/ros2/history-json.mcap" \
        --demo "$OUT/ros2/demonstration-json.mcap" --out "$OUT/ros2/network-json.yaml" --replace > /dev/null
    $SEMNET perform --network "$OUT/ros2/network.yaml" --input "$OUT/ros2/demonstration-bag" --json \
        > "$OUT/ros2/perform-demonstration.json"
}

test_run() {  # one test situation, simulated with the test seed
    $SEMNET simulate --world "$WORLD" --script moving-object --situation "$1" --seed "$TEST_SEED" \
        --out "$OUT/raw/test-$1.mcap" --json > "$OUT/raw/test-$1.json"
}

perform_test() {
    $SEMNET perform --network "$OUT/network.yaml" --input "$OUT/raw/test-$1.mcap" \
        --out "$OUT/perform/$1.mcap" --json > "$OUT/perform/$1.json"
}

closed_loop_sessions() {  # the sensing tutor's history tour and both demonstrations from seed $1
    local s=$1 behavior script situation seconds
    $SEMNET simulate --world "$WORLD" --script explore --tutor sensing --seed "$s" --duration "$HISTORY_S" \
        --out "$OUT/closed_loop/raw-history-$s.mcap" --json > /dev/null
    $SEMNET record-history --ontology "$ONT" --rate "$RATE" --input "$OUT/closed_loop/raw-history-$s.mcap" \
        --out "$OUT/closed_loop/history-$s.mcap" 2> /dev/null
    for spec in "moving_object moving-object blue-box $DEMO_S" "fetch_ball fetch-ball ball-in-bed-room $FETCH_S"; do
        read -r behavior script situation seconds <<< "$spec"
        $SEMNET simulate --world "$WORLD" --script "$script" --situation "$situation" --tutor sensing --seed "$s" \
            --duration "$seconds" --out "$OUT/closed_loop/raw-$behavior-$s.mcap" --json > /dev/null
        $SEMNET record-demo --ontology "$ONT" --rate "$RATE" --behavior "$behavior" \
            --input "$OUT/closed_loop/raw-$behavior-$s.mcap" --out "$OUT/closed_loop/$behavior-$s.mcap" 2> /dev/null
    done
}

closed_loop_runs() {  # learn from every seed's sessions, then PSL drives the robot in three situations
    local cl_sessions=() s situation task
    for ((s = 0; s < CL_DEMOS; s++)); do
        cl_sessions+=(--history "$OUT/closed_loop/history-$s.mcap")
    done
    for ((s = 0; s < CL_DEMOS; s++)); do
        cl_sessions+=(--demo "$OUT/closed_loop/moving_object-$s.mcap" --demo "$OUT/closed_loop/fetch_ball-$s.mcap")
    done
    $SEMNET learn --test paper --ontology "$ONT" "${cl_sessions[@]}" --out "$OUT/closed_loop/network.yaml" --replace \
        > "$OUT/closed_loop/learn.txt"
    for spec in "blue-box moving-object" "ball-in-bed-room fetch-ball" "red-ball moving-object"; do
        read -r situation task <<< "$spec"
        $SEMNET perform --network "$OUT/closed_loop/network.yaml" --sim "$WORLD" --situation "$situation" --task "$task" \
            --seed "$TEST_SEED" --out "$OUT/perform/closed-loop-$situation.mcap" --json \
            > "$OUT/perform/closed-loop-$situation.json"
    done
    live_loop blue-box
}

live_loop() {  # the closed loop of situation $1 over the protocol (docs/live.md): served, driven live
    if ! $PYTHON -c "import foxglove, websockets" 2> /dev/null; then
        echo "live loop skipped: pip install 'semnet-lfd[live]' for it" >&2
        return 0
    fi
    local served="$OUT/perform/live-served-$1.json" log="$OUT/perform/live-served-$1.log" url="" i pid
    : > "$log"  # there before the server starts: the loop below reads it at once
    $SEMNET simulate --world "$WORLD" --serve ws://127.0.0.1:0 --situation "$1" --seed "$TEST_SEED" --speed 0 \
        --json > "$served" 2> "$log" &
    pid=$!
    # the first line on stderr names the port the system chose; waits while the server lives
    # (at most 20 min, a guard against a hang, not a limit a loaded machine reaches)
    for ((i = 0; i < 12000; i++)); do
        url="$(sed -n 's/^serving //p' "$log" 2> /dev/null || true)"
        [[ -n "$url" ]] && break
        kill -0 "$pid" 2> /dev/null || break
        sleep 0.1
    done
    if [[ -z "$url" ]]; then
        kill "$pid" 2> /dev/null || true
        echo "simulate --serve did not start: $(cat "$log")" >&2
        return 1
    fi
    $SEMNET perform --network "$OUT/closed_loop/network.yaml" --live "$url" --drive --world "$WORLD" \
        --topics demos/moving_object/live-topics.yaml --json > "$OUT/perform/live-$1.json"
    wait "$pid"
    $PYTHON - "$served" "$OUT/perform/closed-loop-$1.json" << 'EOF'
import json
import sys

served, ref = (json.load(open(path)) for path in sys.argv[1:])
live, sim = (served["succeeded"], served["success_s"]), (ref["succeeded"], ref["success_s"])
if live != sim:
    sys.exit(f"the live closed loop (succeeded, success_s) {live} differs from perform --sim's {sim}")
print(f"live closed loop over the protocol: succeeded {live[0]} after {live[1]} s, as perform --sim", file=sys.stderr)
EOF
}

default_leg() {  # the same two behaviours learned with the default test, and the test situations performed on it
    $SEMNET learn --ontology "$ONT" --history "$OUT/history.mcap" --demo "$OUT/demonstration.mcap" \
        --out "$OUT/network-default.yaml" --replace > "$OUT/learn-default.txt"
    $SEMNET learn --ontology "$ONT" --history "$OUT/history.mcap" --demo "$OUT/fetch-ball.mcap" \
        --out "$OUT/network-default.yaml" > /dev/null
    mkdir -p "$OUT/perform-default"
    for sit in "${SITUATIONS[@]}"; do
        $SEMNET perform --network "$OUT/network-default.yaml" --input "$OUT/raw/test-$sit.mcap" --json \
            > "$OUT/perform-default/$sit.json"
    done
}

energy_run() {  # re-learn with energy $1, perform the red ball
    $SEMNET learn --test paper --ontology "$ONT" --history "$OUT/history.mcap" --demo "$OUT/demonstration.mcap" \
        --energy "$1" --out "$OUT/energy/network-e$1.yaml" --replace > /dev/null
    $SEMNET perform --network "$OUT/energy/network-e$1.yaml" --input "$OUT/raw/test-red-ball.mcap" \
        --json > "$OUT/energy/red-ball-e$1.json"
}

mkdir -p "$OUT/closed_loop"
spawn paper_sessions
for sit in "${SITUATIONS[@]}"; do spawn test_run "$sit"; done
# The paper's sessions above come from the waypoint tutor, whose steering depends on the
# pose, which PSL cannot see. For the closed loop the tutor is the sensing one (every
# command a function of what the robot senses), with several demonstrations per
# behaviour from jittered start poses, as bench/bench_closedloop.py measures over 20 seeds.
for ((s = 0; s < CL_DEMOS; s++)); do spawn closed_loop_sessions "$s"; done
join

step "2c, 3, 3b, 4: the ROS 2 leg; test situations (seed $TEST_SEED); closed loop ($CL_DEMOS demonstrations per behaviour); energy 1..6; the default test"
spawn ros2_leg
spawn default_leg
for sit in "${SITUATIONS[@]}"; do spawn perform_test "$sit"; done
spawn closed_loop_runs
for energy in 1 2 3 4 5 6; do spawn energy_run "$energy"; done
join

step "5. figures 2-4"
spawn $SEMNET show "$ONT" --activation "$OUT/history.mcap" --out "$REPORT/fig2-history-network.png"
spawn $SEMNET show "$ONT" --activation "$OUT/history.mcap" --out "$REPORT/fig2-history-network.svg"
spawn $SEMNET show "$OUT/network.yaml" --out "$REPORT/fig3-learned-network.png"
spawn $SEMNET show "$OUT/network.yaml" --out "$REPORT/fig3-learned-network.svg"
spawn $SEMNET show "$OUT/network.yaml" --out "$REPORT/fig3-learned-network.dot"
spawn $SEMNET show "$OUT/network.yaml" --activation "$OUT/perform/red-ball.mcap" --out "$REPORT/fig4-performing-red-ball.png"
spawn $SEMNET show "$OUT/network.yaml" --activation "$OUT/perform/red-ball.mcap" --out "$REPORT/fig4-performing-red-ball.svg"
join

step "6. report and targets"
$PYTHON "$here/report.py" --out "$OUT" --report "$REPORT" --seed "$SEED" --rate "$RATE"
