target_sources(obscura_server PRIVATE
    eval/EvalReport.cpp
    eval/EvalRunner.cpp
    eval/EvalScene.cpp
    eval/ImageMetrics.cpp
    eval/SvgChart.cpp
    eval/TextUtil.cpp
)
