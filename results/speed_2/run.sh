#!/usr/bin/env bash
# The code before issue 21 (a87facd) against main's, each command back to back, on one machine.
# /work/wt-before is a checkout of the code before: git worktree add --detach /work/wt-before a87facd
set -u
PY=/work/main/.venv/bin/python
OUT=results/speed_2
run() {  # tree label command...
    local tree=$1 label=$2; shift 2
    echo "== $label: $* ($(date -u +%H:%M:%S))" | tee -a $OUT/log.txt
    (cd $tree && PYTHONPATH=$tree $PY "$@") 2>&1 | grep -v Warning | tee -a $OUT/$label.txt | tail -40 >> $OUT/log.txt
}
run /work/wt-before before_bench -m drill_env.bench
run /work/main after_bench -m drill_env.bench
run /work/wt-before before_train -m agents.bench_train --algos ppo --ppo-steps 4096 --out /work/main/results/speed_2/before_train.md
run /work/main after_train -m agents.bench_train --algos ppo --ppo-steps 4096 --out /work/main/results/speed_2/after_train.md
run /work/wt-before before_tune -m tuning.bench --trials 12 --operators 8 --out /work/main/results/speed_2/before_tune
run /work/main after_tune -m tuning.bench --trials 12 --operators 8 --out /work/main/results/speed_2/after_tune
echo done >> $OUT/log.txt
