# fruitcover: a glasshouse row of the authors' plant model (issue 35): 40 capsicum_plant_6 plants
# (7 fruits each: 280 fruits) every 0.5 m along x (19.5 m), turned by the golden angle one after
# the other so that neighbours differ, on the rail base beside the row. Test data of the shared
# models: run with --model-path ../shared/gazebo/models (from the project folder).
name: shared-row-40
base: rail
plants:
  - {name: plant_0, pose: [0, 0, 0.03, 0, 0, 0.0000], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_1, pose: [0.5, 0, 0.03, 0, 0, 2.4000], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_2, pose: [1, 0, 0.03, 0, 0, 4.7999], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_3, pose: [1.5, 0, 0.03, 0, 0, 0.9167], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_4, pose: [2, 0, 0.03, 0, 0, 3.3167], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_5, pose: [2.5, 0, 0.03, 0, 0, 5.7166], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_6, pose: [3, 0, 0.03, 0, 0, 1.8334], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_7, pose: [3.5, 0, 0.03, 0, 0, 4.2334], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_8, pose: [4, 0, 0.03, 0, 0, 0.3501], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_9, pose: [4.5, 0, 0.03, 0, 0, 2.7501], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_10, pose: [5, 0, 0.03, 0, 0, 5.1501], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_11, pose: [5.5, 0, 0.03, 0, 0, 1.2669], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_12, pose: [6, 0, 0.03, 0, 0, 3.6668], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_13, pose: [6.5, 0, 0.03, 0, 0, 6.0668], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_14, pose: [7, 0, 0.03, 0, 0, 2.1836], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_15, pose: [7.5, 0, 0.03, 0, 0, 4.5835], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_16, pose: [8, 0, 0.03, 0, 0, 0.7003], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_17, pose: [8.5, 0, 0.03, 0, 0, 3.1003], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_18, pose: [9, 0, 0.03, 0, 0, 5.5002], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_19, pose: [9.5, 0, 0.03, 0, 0, 1.6170], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_20, pose: [10, 0, 0.03, 0, 0, 4.0170], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_21, pose: [10.5, 0, 0.03, 0, 0, 0.1337], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_22, pose: [11, 0, 0.03, 0, 0, 2.5337], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_23, pose: [11.5, 0, 0.03, 0, 0, 4.9337], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_24, pose: [12, 0, 0.03, 0, 0, 1.0504], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_25, pose: [12.5, 0, 0.03, 0, 0, 3.4504], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_26, pose: [13, 0, 0.03, 0, 0, 5.8504], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_27, pose: [13.5, 0, 0.03, 0, 0, 1.9672], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_28, pose: [14, 0, 0.03, 0, 0, 4.3671], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_29, pose: [14.5, 0, 0.03, 0, 0, 0.4839], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_30, pose: [15, 0, 0.03, 0, 0, 2.8839], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_31, pose: [15.5, 0, 0.03, 0, 0, 5.2838], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_32, pose: [16, 0, 0.03, 0, 0, 1.4006], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_33, pose: [16.5, 0, 0.03, 0, 0, 3.8006], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_34, pose: [17, 0, 0.03, 0, 0, 6.2005], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_35, pose: [17.5, 0, 0.03, 0, 0, 2.3173], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_36, pose: [18, 0, 0.03, 0, 0, 4.7173], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_37, pose: [18.5, 0, 0.03, 0, 0, 0.8340], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_38, pose: [19, 0, 0.03, 0, 0, 3.2340], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
  - {name: plant_39, pose: [19.5, 0, 0.03, 0, 0, 5.6340], mesh: model://capsicum_plant_6/meshes/VG07_6.dae}
