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

TEST(Base64, Rfc4648TestVectorsAndBinaryBytes) {
  // RFC 4648 §10.
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  // Bytes above 127 and zeros (a signed char must not sign-extend into the table index).
  EXPECT_EQ(base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

}  // namespace
}  // namespace fruitcover
