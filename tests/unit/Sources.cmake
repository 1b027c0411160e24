target_sources(obscura_unit_tests PRIVATE
    unit/ChestCtPhantomTest.cpp
    unit/DemoVolumesTest.cpp
    unit/DetachedDataTest.cpp
    unit/LoadBudgetTest.cpp
    unit/MeshParserLimitsTest.cpp
    unit/DicomLoaderTest.cpp
    unit/MetaImageLoaderTest.cpp
    unit/NiftiLoaderTest.cpp
    unit/NrrdLoaderTest.cpp
    unit/RawLoaderTest.cpp
    unit/TiffLoaderTest.cpp
    unit/VolumeGeometryTest.cpp
    unit/VolumeLoaderTest.cpp
    unit/VolumeTest.cpp
    unit/VtiLoaderTest.cpp
    unit/VtkLoaderTest.cpp
)
