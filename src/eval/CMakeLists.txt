lotus_add_library(eval
  SOURCES compare.cc evaluation.cc metrics.cc
          pca.cc report.cc report_compare.cc report_html.cc report_image.cc report_svg.cc
  DEPS lotus_core lotus_data lotus_sim lotus_skills lotus_policy Eigen3::Eigen
  PRIVATE_DEPS PNG::PNG GIF::GIF)
