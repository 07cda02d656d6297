# The live page in headless Chromium driven by puppeteer-core (label browser;
# scripts/test-browser.sh): a short main job with the bridge, the page must show it.
add_test(NAME browser_live_page
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_page_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(browser_live_page PROPERTIES LABELS browser TIMEOUT 300 SKIP_RETURN_CODE 77)
