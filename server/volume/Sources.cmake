target_sources(obscura_server PRIVATE
    volume/Base64.cpp
    volume/DemoVolumes.cpp
    volume/DicomLoader.cpp
    volume/Inflate.cpp
    volume/LoaderSupport.cpp
    volume/MetaImageLoader.cpp
    volume/NiftiLoader.cpp
    volume/NrrdLoader.cpp
    volume/RawLoader.cpp
    volume/TiffLoader.cpp
    volume/Volume.cpp
    volume/VolumeLoader.cpp
    volume/VoxelDecode.cpp
    volume/VtiLoader.cpp
    volume/VtkLoader.cpp
    volume/XmlScanner.cpp
)
