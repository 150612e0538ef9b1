# tests of milepost_eskf
