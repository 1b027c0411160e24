# CPU-only tests of the render core (no GL context needed).
target_sources(obscura_unit_tests PRIVATE
    unit/TransferFunctionTest.cpp
    unit/CameraTest.cpp
    unit/MethodParametersTest.cpp
    unit/StructureCacheTest.cpp
    unit/StructureKeyTest.cpp
    unit/PyramidTest.cpp
    unit/BrickGridTest.cpp
    unit/BrickSlotLruTest.cpp
    unit/EvalTest.cpp
    unit/FlipTest.cpp
    unit/BandingTest.cpp
    unit/LhistPreprocessTest.cpp
    unit/LhistCacheTest.cpp
    unit/BackgroundJobsTest.cpp
    unit/CodewordNeighboursTest.cpp
    unit/LinkedViewsTest.cpp
    unit/MeasurementTest.cpp
    unit/OrientationLabelsTest.cpp
    unit/ScreenshotAnnotationTest.cpp
    unit/RegionStatisticsTest.cpp
    unit/SliceGoldenTest.cpp
    unit/SliceRendererTest.cpp
    unit/ViewPlaneTest.cpp
    support/GoldenImage.cpp
    unit/SampleCountTest.cpp
)
