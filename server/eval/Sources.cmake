target_sources(obscura_render PRIVATE
    eval/Banding.cpp
    eval/Convolution.cpp
    eval/DisplayImage.cpp
    eval/EvalReport.cpp
    eval/EvalRunner.cpp
    eval/EvalScene.cpp
    eval/Flip.cpp
    eval/ImageMetrics.cpp
    eval/SvgChart.cpp
    eval/TextUtil.cpp
)
