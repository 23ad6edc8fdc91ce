# The dashboard's page (chute-web): build.sh runs npm ci of the committed
# lockfile in <build>/web-page and esbuild into <build>/python/chute/web/static,
# beside the compiled schema, where the gateway finds it (and the install
# rule takes it from). Without node or npm the page is skipped with a
# message: everything else builds and tests without it.
set(static ${PROJECT_BINARY_DIR}/python/chute/web/static)
find_program(CHUTE_NODE node)
find_program(CHUTE_NPM npm)
if(CHUTE_NODE AND CHUTE_NPM)
  file(GLOB page_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
  add_custom_command(
    OUTPUT ${static}/index.html ${static}/main.js ${static}/main.css
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build.sh ${PROJECT_BINARY_DIR}/web-page ${static}
    DEPENDS build.sh package.json package-lock.json .npmrc ${page_sources}
    COMMENT "chute-web page: npm ci and esbuild into ${static}"
    VERBATIM)
  add_custom_target(chute_web_page ALL DEPENDS ${static}/index.html ${static}/main.js ${static}/main.css)
else()
  message(STATUS "chute-web page: node or npm not found: the dashboard's page is not built "
                 "(deploy/install-deps.sh installs them)")
  add_custom_target(chute_web_page ALL
    COMMAND ${CMAKE_COMMAND} -E echo "chute-web page: skipped, node or npm not found (deploy/install-deps.sh)"
    VERBATIM)
endif()
