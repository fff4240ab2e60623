# ldv_audio: the velocity-to-voice pipeline (spike repair, band-pass, noise-tracking enhancer, AGC,
# limiter), objective quality (STOI, segmental SNR, log-spectral distance), playback (PortAudio or
# a null sink on the shared clock), the PortAudio velocity input and crash-safe WAV recording.
ldv_add_library(ldv_audio PUBLIC ldv_devices PRIVATE PkgConfig::PORTAUDIO PkgConfig::SNDFILE)
