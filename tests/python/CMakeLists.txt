# The Python side, run by ctest with RUBBLE_PYTHON (default /usr/bin/python3): the reader package python/rubble,
# the XDMF sidecars read back with meshio, `rubble show` (frames, MP4 with ffmpeg) and `rubble report`
# rendered by headless Chromium. One fixture (a solved tiny scene and a tiny campaign) feeds them all.
# Exit code 77 = skipped (a Debian package the test needs is not installed; scripts/setup.sh installs them).
set(PY_ENV "PYTHONPATH=${CMAKE_SOURCE_DIR}/python" "RUBBLE_BINARY=$<TARGET_FILE:rubble>"
  "RUBBLE_SOURCE_DIR=${CMAKE_SOURCE_DIR}" "RUBBLE_FIXTURE=${CMAKE_CURRENT_BINARY_DIR}/fixture"
  "RUBBLE_PYTHON=${RUBBLE_PYTHON}" "RUBBLE_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "TMPDIR=${RUBBLE_TEST_TMPDIR}" "RUBBLE_COST_MODEL=${CMAKE_CURRENT_BINARY_DIR}/fixture/cost_model.json")
add_test(NAME python_fixture COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_fixture.py)
set_tests_properties(python_fixture PROPERTIES FIXTURES_SETUP python_case ENVIRONMENT "${PY_ENV}"
  LABELS python TIMEOUT 300)
foreach(t reader hostile_reader xdmf show report install compare escape_origin outcome_history examples)
  add_test(NAME python_${t} COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python_${t} PROPERTIES FIXTURES_REQUIRED python_case ENVIRONMENT "${PY_ENV}"
    LABELS python SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
# scripts/spin_limit.py's formulas against closed forms: no fixture needed.
add_test(NAME python_spin_limit COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_spin_limit.py)
set_tests_properties(python_spin_limit PROPERTIES ENVIRONMENT "${PY_ENV}" LABELS python SKIP_RETURN_CODE 77 TIMEOUT 120)
# scripts/material_map.py combines each setting's piles' spin limits: no fixture needed.
add_test(NAME python_material_map COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_material_map.py)
set_tests_properties(python_material_map PROPERTIES ENVIRONMENT "${PY_ENV}" LABELS python SKIP_RETURN_CODE 77 TIMEOUT 60)
# The docs name files and functions that exist (tests/python/test_docs_names.py): no fixture needed.
add_test(NAME python_docs_names COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_docs_names.py ${CMAKE_SOURCE_DIR})
set_tests_properties(python_docs_names PROPERTIES LABELS python SKIP_RETURN_CODE 77 TIMEOUT 60)
# analysis/plots/plot_common.save under a full disk: no fixture needed.
add_test(NAME python_plot_save COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_save.py)
set_tests_properties(python_plot_save PROPERTIES ENVIRONMENT "${PY_ENV}" LABELS python SKIP_RETURN_CODE 77 TIMEOUT 60)
# analysis/plots/plot_spin.py draws the bootstrap intervals it reads: no fixture needed.
add_test(NAME python_plot_spin COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_spin.py)
set_tests_properties(python_plot_spin PROPERTIES ENVIRONMENT "${PY_ENV}" LABELS python SKIP_RETURN_CODE 77 TIMEOUT 60)
# scripts/provenance_spin.py on a hand-made database: no fixture needed.
add_test(NAME python_provenance_spin COMMAND ${RUBBLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_provenance_spin.py)
set_tests_properties(python_provenance_spin PROPERTIES LABELS python TIMEOUT 60)
