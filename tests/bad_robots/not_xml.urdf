this is a robot, honestly: <robot name="r"
