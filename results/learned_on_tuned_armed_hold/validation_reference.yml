return: -24.226475531767147
E_tot: 32.50224594339388
safety_stop: 0.0
holes_drilled: 3.0
operators:
- 985062
- 926978
- 907524
- 981327
- 950362
- 972949
- 955991
- 981585
- 939414
- 903358
- 984657
- 986317
base:
  return: -9.599659431836388
  E_tot: 26.552576098508002
  safety_stop: 0.0
  holes_drilled: 3.0
  operators:
  - 985062
  - 926978
  - 907524
  - 981327
  - 950362
  - 972949
  - 955991
  - 981585
  - 939414
  - 903358
  - 984657
  - 986317
  source: results/tuned_damping/schedule.json
