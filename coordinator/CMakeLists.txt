# gtos-coordinator (stages, job store, DDS executor) and the monitor CLI: see README.md.
