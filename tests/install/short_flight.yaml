# A few seconds of flight for install_test: enough for every process of the installed stack to
# publish, the recorder to write and the report to read it.
name: install test flight
steps:
  - {t: 0, command: arm}
  - {t: 1, command: engage}
  - {t: 1, velocity: [0.0, 0.1]}
  - {t: 3, command: land}
