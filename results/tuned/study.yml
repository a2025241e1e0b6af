guidance: true
max_time_increase: 0.05
objectives: effort
operators: 8
seed: 0
space: full
storage: results/tuned/study.journal
study_name: drill-schedule
