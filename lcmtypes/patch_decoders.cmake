# Run after lcm-gen:
#   cmake -DDIR=<dir of the generated .hpp> -DTYPES=a_t,b_t,... -P patch_decoders.cmake
# LCM 1.3.1's C++ decoder checks a string's length only from above
# (`if(__name_len__ > maxlen - pos) return -1;`), then copies `length - 1` bytes. A length of
# 0x80000000 in a datagram overflows that subtraction to 2^31 - 1 and reads 2 GB past the buffer,
# which crashes any process that receives a string-bearing type; a length of 0 or below throws
# std::length_error. Fuzzing found it (docs/RELIABILITY.md). This adds the check from below, so
# such a datagram is undecodable like any other malformed one.
string(REPLACE "," ";" types "${TYPES}")
foreach(type IN LISTS types)
  set(h "${DIR}/${type}.hpp")
  file(READ "${h}" text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]*_len(__)?) > maxlen - pos\\) return -1;"
         "if(\\1 < 1 || \\1 > maxlen - pos) return -1;" patched "${text}")
  if(patched MATCHES "if\\(__[A-Za-z0-9_]*_len(__)? > maxlen - pos\\)")
    message(FATAL_ERROR "${h}: a string length check was left unpatched")
  endif()
  # UBF_STATUS's keys: lcm-gen resizes the vector of strings to the count, which destroys the
  # strings beyond it, and growing again allocates each one anew. A receiver's status is sized
  # to the capacities once (bus::ReserveDecoded); grow only, so no decode allocates. The count
  # says how many are in use (Check(ubf_status_t) needs the vector to hold at least that many).
  if(type STREQUAL "ubf_status_t")
    string(REPLACE "this->input_reject_key.resize(this->input_reject_count);"
           "if(this->input_reject_count < 0) return -1; if(this->input_reject_key.size() < static_cast<std::size_t>(this->input_reject_count)) this->input_reject_key.resize(this->input_reject_count);"
           patched "${patched}")
    if(NOT patched MATCHES "input_reject_key.size\\(\\) < ")
      message(FATAL_ERROR "${h}: the key vector's resize was not patched")
    endif()
  endif()
  if(NOT patched STREQUAL text)
    file(WRITE "${h}" "${patched}")
  endif()
endforeach()
