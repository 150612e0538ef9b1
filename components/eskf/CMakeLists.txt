# milepost_eskf
