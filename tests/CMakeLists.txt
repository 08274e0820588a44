find_package(Catch2 REQUIRED)
include(Catch)

# One Catch2 binary for every module's unit tests; tests mirror the module folders.
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp)
add_executable(solidray_tests ${TEST_SOURCES})
target_link_libraries(solidray_tests PRIVATE solidray_render Catch2::Catch2WithMain)
target_compile_definitions(solidray_tests PRIVATE
  SOLIDRAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SOLIDRAY_BINARY="$<TARGET_FILE:solidray>")
add_dependencies(solidray_tests solidray)
# ThreadSanitizer runs only the threaded render tests (tools/dev tsan: every test whose name
# mentions threads); they live in these files, so a TSan build compiles just them.
if(SOLIDRAY_TSAN)
  add_executable(solidray_thread_tests ${CMAKE_SOURCE_DIR}/tests/render/trace_test.cpp
                 ${CMAKE_SOURCE_DIR}/tests/render/radiosity_test.cpp ${CMAKE_SOURCE_DIR}/tests/render/photons_test.cpp)
  target_link_libraries(solidray_thread_tests PRIVATE solidray_render Catch2::Catch2WithMain)
  target_compile_definitions(solidray_thread_tests PRIVATE
    SOLIDRAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SOLIDRAY_BINARY="$<TARGET_FILE:solidray>")
  add_dependencies(solidray_thread_tests solidray)  # the radiosity test runs the binary in pieces
endif()
# A test whose oracle is missing (povray, POV-Ray's include files) prints SOLIDRAY-SKIP
# (tests/oracle.h) and is reported as skipped, not passed; `tools/dev test` fails on any skip.
# The tests write EXR files in-process: they find the OpenImageIO module through SOLIDRAY_MODULE_DIR,
# as no build path is compiled into the library.
# --warn NoTests: a test whose name CTest cannot pass whole (a ';' splits it) runs nothing, and
# that must fail, not pass.
catch_discover_tests(solidray_tests EXTRA_ARGS --warn NoTests
                     PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "SOLIDRAY-SKIP:"
                     ENVIRONMENT "SOLIDRAY_MODULE_DIR=${CMAKE_BINARY_DIR}")

# One comparison test per scene: solidray against a live POV-Ray render of the same file.
# The examples are compared too.
file(GLOB SCENE_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/scenes/*.scene ${CMAKE_SOURCE_DIR}/examples/*.scene)
# Scenes named noise_* use noise patterns; solidray's noise is POV-Ray's (measured from povray,
# tools/noise/), so they pass on the default strict bar like every other scene.
foreach(scene ${SCENE_FILES})
  get_filename_component(name ${scene} NAME_WE)
  set(bar "")
  if(name MATCHES "^jitter_")
    # Jittered area lights: POV-Ray's random jitter against our hashed one (README, "Tests").
    set(bar --min-ssim 0.95 --max-mean-shift 1)
  endif()
  if(name MATCHES "^focal_blur_")
    # Focal blur: POV-Ray picks sub-pixel and lens positions from its hash tables, solidray from
    # its own hash, with POV-Ray's grids, rounds and confidence test (camera rays within 0.4 % of
    # povray's count). Measured at 160x120: focal_blur_spheres SSIM 0.943, mean shift 0.09/255;
    # focal_blur_hex 0.983, 0.03/255 (README, "Focal blur").
    set(bar --min-ssim 0.92 --max-mean-shift 1)
  endif()
  if(name MATCHES "^radiosity_")
    # Radiosity: both renderers sample, and povray's own result changes with its thread count
    # (measured spread between its 1-, 2- and 4-thread renders: block SSIM 0.970-0.998, mean
    # shift up to 0.46/255; README, "Radiosity").
    set(bar --min-ssim 0.95 --max-mean-shift 1.5)
  endif()
  if(name MATCHES "^photons_")
    # Photons: both renderers jitter the photon grid and pick the gather radius from sample
    # photons with their own random numbers (measured: block SSIM 0.994-0.998, mean shift up to
    # 0.12/255; README, "Photons").
    set(bar --min-ssim 0.97 --max-mean-shift 0.5)
  endif()
  if(name MATCHES "^crand_")
    # crand: both renderers subtract their own random numbers pixel by pixel, so block SSIM drops
    # (measured 0.70 at crand 0.3); the mean darkening is what must agree (measured mean shift
    # 0.11/255; with crand ignored it is 9.98/255).
    set(bar --min-ssim 0.6 --max-mean-shift 1)
  endif()
  add_test(NAME scene.${name}
    COMMAND solidray compare ${scene} --width 160 --height 120 --threads 2 --no-aa --quiet ${bar}
            --out ${CMAKE_BINARY_DIR}/compare/${name})
  set_tests_properties(scene.${name} PROPERTIES LABELS scene)
endforeach()

# Anti-aliasing against POV-Ray's method 1 without jitter (+A0.3 +AM1 +R3 -J).
add_test(NAME scene.aa.first_light
  COMMAND solidray compare ${CMAKE_SOURCE_DIR}/examples/first_light.scene --width 160 --height 120 --threads 2
          --aa 0.3 --quiet --out ${CMAKE_BINARY_DIR}/compare/aa_first_light)
set_tests_properties(scene.aa.first_light PROPERTIES LABELS scene)

# Method 2 (+AM2, recursive corner subdivision) matches POV-Ray's exactly without jitter.
add_test(NAME scene.aa.method2_glass_and_mirrors
  COMMAND solidray compare ${CMAKE_SOURCE_DIR}/examples/glass_and_mirrors.scene --width 160 --height 120
          --threads 2 --aa 0.1 --aa-method 2 --aa-depth 3 --quiet --out ${CMAKE_BINARY_DIR}/compare/aa_method2)
set_tests_properties(scene.aa.method2_glass_and_mirrors PROPERTIES LABELS scene)

# With jitter (+J) both renderers move the AA samples by their own deterministic tables, so edge
# pixels differ sample by sample: these pass on block SSIM >= 0.95 and a mean colour within 1/255
# (README, "Tests").
foreach(method 1 2)
  add_test(NAME scene.aa.jitter_m${method}_first_light
    COMMAND solidray compare ${CMAKE_SOURCE_DIR}/examples/first_light.scene --width 160 --height 120 --threads 2
            --aa 0.3 --aa-method ${method} --jitter 1 --min-ssim 0.95 --max-mean-shift 1 --quiet
            --out ${CMAKE_BINARY_DIR}/compare/aa_jitter_m${method})
  set_tests_properties(scene.aa.jitter_m${method}_first_light PROPERTIES LABELS scene)
endforeach()

# Without povray on PATH `solidray compare` says so (exit 3): every comparison above is then
# skipped, not passed.
get_property(registered_tests DIRECTORY PROPERTY TESTS)
foreach(test ${registered_tests})
  if(test MATCHES "^scene\\.")
    set_tests_properties(${test} PROPERTIES SKIP_REGULAR_EXPRESSION "'povray' was not found on PATH")
  endif()
endforeach()

# Every POV-Ray sample scene parses or stops at a named feature: no crash, no timeout. Without
# povray-examples the corpus cannot be read: skipped, not passed.
add_test(NAME corpus.check
  COMMAND solidray compare --corpus /usr/share/doc/povray/examples --check-only --time-limit 60
          --out ${CMAKE_BINARY_DIR}/corpus-check)
set_tests_properties(corpus.check PROPERTIES LABELS corpus TIMEOUT 1800
  SKIP_REGULAR_EXPRESSION "cannot read '/usr/share/doc/povray/examples'")

# Every example parses with no diagnostic at all and renders at 32x32.
file(GLOB EXAMPLE_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.scene)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
foreach(example ${EXAMPLE_FILES})
  get_filename_component(name ${example} NAME_WE)
  add_test(NAME example.check.${name} COMMAND solidray check ${example})
  set_tests_properties(example.check.${name} PROPERTIES LABELS unit FAIL_REGULAR_EXPRESSION "warning|error")
  add_test(NAME example.${name}
    COMMAND solidray render ${example} --width 32 --height 32 --quiet
            -o ${CMAKE_BINARY_DIR}/examples/${name}.png)
  set_tests_properties(example.${name} PROPERTIES LABELS unit)
endforeach()

# The grid accelerator gives the BVH's image bit for bit.
set(ACCEL_SCENES
  "csg_field|${CMAKE_SOURCE_DIR}/bench/scenes/csg_field.scene|"
  "spheres|${CMAKE_SOURCE_DIR}/bench/scenes/spheres.scene|N=3000"
  "glass_and_mirrors|${CMAKE_SOURCE_DIR}/examples/glass_and_mirrors.scene|"
  "coincident_faces|${CMAKE_SOURCE_DIR}/tests/scenes/coincident_faces.scene|")
foreach(entry ${ACCEL_SCENES})
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 name)
  list(GET fields 1 scene)
  list(LENGTH fields count)
  set(define "")
  if(count GREATER 2)
    list(GET fields 2 define)
  endif()
  add_test(NAME accel.grid.${name}
    COMMAND ${CMAKE_COMMAND} -DSOLIDRAY=$<TARGET_FILE:solidray> -DSCENE=${scene} -DDEFINE=${define}
            -DOUT=${CMAKE_BINARY_DIR}/accel/${name} -P ${CMAKE_SOURCE_DIR}/tests/same_image.cmake)
  set_tests_properties(accel.grid.${name} PROPERTIES LABELS unit)
endforeach()
add_test(NAME accel.bad_value COMMAND solidray render x.scene --accel kd)
set_tests_properties(accel.bad_value PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "bad value 'kd' for --accel \\(expected bvh, grid or none\\)")

# Rendering across a real Slurm: tools/slurm installs Debian's slurm-wlm and munge if needed and
# starts a one-node cluster on this machine (a fixture, so that these never skip: a failed set-up
# fails them); the daemons are stopped afterwards.
set(SLURM_ENV "SLURM_CONF=/tmp/solidray-slurm/slurm.conf")
add_test(NAME slurm.start COMMAND bash ${CMAKE_SOURCE_DIR}/tools/slurm start)
add_test(NAME slurm.stop COMMAND bash ${CMAKE_SOURCE_DIR}/tools/slurm stop)
set_tests_properties(slurm.start PROPERTIES FIXTURES_SETUP slurm LABELS slurm TIMEOUT 600)
set_tests_properties(slurm.stop PROPERTIES FIXTURES_CLEANUP slurm LABELS slurm)
foreach(name end_to_end resume)
  add_test(NAME slurm.${name}
    COMMAND bash ${CMAKE_SOURCE_DIR}/tests/slurm/${name}.sh $<TARGET_FILE:solidray> ${CMAKE_BINARY_DIR}/slurm/${name})
  set_tests_properties(slurm.${name} PROPERTIES FIXTURES_REQUIRED slurm RESOURCE_LOCK slurm LABELS slurm
    TIMEOUT 300 ENVIRONMENT "${SLURM_ENV}" PASS_REGULAR_EXPRESSION "PASS")
endforeach()

# The install: binary, module and docs in a prefix, the module found there and not in the build.
add_test(NAME install.prefix
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSCENE=${CMAKE_SOURCE_DIR}/examples/first_light.scene
          -DOUT=${CMAKE_BINARY_DIR}/install-test -P ${CMAKE_SOURCE_DIR}/tests/install.cmake)
set_tests_properties(install.prefix PROPERTIES LABELS unit)

# The compare report in a real browser: a small comparison and a corpus of three scenes rendered
# with live povray, report.html and summary.html driven in Debian's headless chromium through
# puppeteer-core (tests/report, pinned in package-lock.json). tools/dev installs chromium, node and
# the npm packages; when one is missing the test fails, it does not skip.
add_test(NAME report.browser
  COMMAND node ${CMAKE_SOURCE_DIR}/tests/report/report_test.js $<TARGET_FILE:solidray> ${CMAKE_BINARY_DIR}/report-test)
set_tests_properties(report.browser PROPERTIES LABELS report TIMEOUT 300 PASS_REGULAR_EXPRESSION "^PASS: ")
