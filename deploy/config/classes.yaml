# Class map of the detectors: class id i of a model's output is classes[i] (TUMTraf names,
# upper case). Give a model another map with detector.onnx.class_map or <model>.classes.yaml.
classes: [PEDESTRIAN, BICYCLE, CAR, MOTORCYCLE, BUS, TRUCK, EMERGENCY_VEHICLE]
