#!/usr/bin/env bash
# A stand-in cluster for the tests: start the job script in the background, print a job id.
jobscript="${!#}"
nohup bash "$jobscript" > "${jobscript}.out" 2>&1 &
echo "local-$!"
