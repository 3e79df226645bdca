evfuse_add_test(test_eval SOURCES test_evaluator.cpp LIBS evfuse_eval)

# The C++ evaluator against an independent numpy implementation (reference_eval.py) on 100
# random ground-truth / prediction pairs, both metrics: every AP, precision and recall to 1e-6.
if(TARGET evfuse)
  add_test(NAME eval.cross_check_numpy
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cross_check.py
                   --evfuse $<TARGET_FILE:evfuse> --cases 100 --seed 1)
  set_tests_properties(eval.cross_check_numpy PROPERTIES LABELS unit TIMEOUT 600)
endif()
