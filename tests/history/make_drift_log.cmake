# The history_drift_log fixture: the slow-drift scenario's log (catenary-synth) and what the
# pipeline publishes for it (catenaryd --replay --history with the bundled configuration) and its trip history, in OUT.
file(MAKE_DIRECTORY ${OUT})
file(REMOVE ${OUT}/history.db ${OUT}/history.db-wal ${OUT}/history.db-shm)
execute_process(
  COMMAND ${SYNTH} --scenario ${SOURCE}/config/scenarios/slow-drift.json --out ${OUT}/drift.log
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "catenary-synth failed (${rc})")
endif()
execute_process(
  COMMAND ${CATENARYD} --config ${SOURCE}/config/catenaryd.json --replay ${OUT}/drift.log
          --out ${OUT}/replay.jsonl --history ${OUT}/history.db
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "catenaryd --replay failed (${rc})")
endif()
