# Robustness corpus of the recording and calibration readers (run_corpus.sh).
add_test(NAME corpus.readers
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_corpus.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_SOURCE_DIR})
sins_check(corpus.readers)
