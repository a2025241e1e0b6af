guidance: true
max_time_increase: 0.05
objectives: effort
operators: 8
seed: 0
space: full
storage: /work/main/results/speed_2/before_tune/jobs1_median/study.journal
study_name: bench
