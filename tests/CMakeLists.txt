# Numerical regression tests. Each asserts numbers that can fail; tolerances are
# explained next to each check.
function(plydem_test name)
  add_executable(test_${name} ${name}.cc)
  target_link_libraries(test_${name} plydem_lib)
  deal_ii_setup_target(test_${name})
  add_test(NAME ${name} COMMAND test_${name})
endfunction()

plydem_test(static_mechanics)
