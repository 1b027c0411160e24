# Web client tier (tests/web): Node's built-in test runner.
#   WebClientCodecTest: the page's protocol codec in Node, no browser.
#   WebClientBrowserGLTest: playwright-core driving Debian's chromium against
#   a real obscura-server (GL on llvmpipe), on the page served at /.
# Both need `npm ci` in tests/web (deploy/test.sh runs it); without
# node_modules they are skipped (exit 77), never silently passed.
set(OBSCURA_WEB_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
add_test(NAME WebClientCodecTest
    COMMAND sh ${OBSCURA_WEB_TEST_DIR}/run-node-test.sh protocol.test.js firstRunUnits.test.js
        orientationCube.test.js)
add_test(NAME WebClientBrowserGLTest
    COMMAND ${CMAKE_COMMAND} -E env OBSCURA_SERVER_BINARY=$<TARGET_FILE:obscura-server>
        sh ${OBSCURA_WEB_TEST_DIR}/run-node-test.sh client.test.js auth.test.js firstRun.test.js
            slices.test.js overlays.test.js orientation.test.js video.test.js)
set_tests_properties(WebClientCodecTest WebClientBrowserGLTest PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 600)
