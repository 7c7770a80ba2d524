# cmake -DOUT=file.cpp -DIN=scenarios/default.yaml -DSYMBOL=kDefaultScenarioYaml -P embed_text.cmake
# Writes `extern const std::string_view trackgrasp::sim::detail::SYMBOL` holding IN's text.
file(READ ${IN} text)
set(body "// Generated from ${IN} by embed_text.cmake. Do not edit.\n#include <string_view>\n\n")
string(APPEND body "namespace trackgrasp::sim::detail {\n")
string(APPEND body "extern const std::string_view ${SYMBOL};\n")
string(APPEND body "const std::string_view ${SYMBOL} = R\"embedded(${text})embedded\";\n")
string(APPEND body "}  // namespace trackgrasp::sim::detail\n")
file(WRITE ${OUT}.tmp "${body}")
file(RENAME ${OUT}.tmp ${OUT})
