ctab_add_test(ctab_trust_test
  SOURCES keys_test.cc sign_verify_test.cc signature_file_test.cc
  LIBS ctab_trust)
