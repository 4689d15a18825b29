#include "fruitcover/core/text.hpp"

#include <gtest/gtest.h>

namespace fruitcover {
namespace {

TEST(ParseFiniteNumbers, ValuesAndBadTokens) {
  const ParsedNumbers ok = parseFiniteNumbers("  1 -2.5e-1\t3  ");
  EXPECT_FALSE(ok.bad_token);
  EXPECT_EQ(ok.values, (std::vector<double>{1.0, -0.25, 3.0}));
  EXPECT_EQ(parseFiniteNumbers("1 nan 2").bad_token.value(), "nan");
  EXPECT_EQ(parseFiniteNumbers("1 inf").bad_token.value(), "inf");
  EXPECT_EQ(parseFiniteNumbers("1 2x").bad_token.value(), "2x");
  EXPECT_TRUE(parseFiniteNumbers("").values.empty());
}

TEST(HtmlEscape, EscapesMarkupAndQuotesOnly) {
  EXPECT_EQ(htmlEscape("a < b && c > \"d\" 'e' 30 °"), "a &lt; b &amp;&amp; c &gt; &quot;d&quot; 'e' 30 °");
  EXPECT_EQ(htmlEscape("&amp;"), "&amp;amp;");
  EXPECT_EQ(htmlEscape(""), "");
}

}  // namespace
}  // namespace fruitcover
