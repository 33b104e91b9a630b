# imported from models/chain40.urdf by flexmill import-urdf
# the root link 'base_link' is the base (its inertia is dropped)
name: chain40
gravity: [0, 0, -9.81]
bodies:
  - name: link1            # URDF joint 'j1'
    parent: base
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0, 0.3], rpy: [0.05, -0.03, 0.1]}}
    mass: 1.25
    com: [0.01, -0.005, 0.052]
    inertia: {xx: 0.011104120198927678, yy: 0.013137237715171642, zz: 0.006758642085900673,
              xy: -0.000816432192403745, xz: 0.0006194087249199809, yz: 0.0009570265385374125}
  - name: link2            # URDF joint 'j2'
    parent: link1
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1.5
    com: [0.02, 0, 0.054]
    inertia: {xx: 0.012104474502501222, yy: 0.014588054985464198, zz: 0.007307470512034579,
              xy: -0.0009286701793589245, xz: 0.0006796897336723894, yz: 0.0011450787315585853}
  - name: link3            # URDF joint 'j3'
    parent: link2
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 1.75
    com: [0, -0.005, 0.056]
    inertia: {xx: 0.012790290233228512, yy: 0.011919989735514381, zz: 0.007789720031257108,
              xy: 9.69867732426744e-05, xz: 0.0008911500063661269, yz: 0.0008017084113261406}
  - name: link4            # URDF joint 'j4'
    parent: link3
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 2
    com: [0.01, 0, 0.058]
    inertia: {xx: 0.013737763008775094, yy: 0.013374680992637358, zz: 0.006387555998587554,
              xy: -7.812658351865365e-05, xz: 0.001346583286049078, yz: 0.0010493149208378543}
  - name: link5            # URDF joint 'j5'
    parent: link4
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 1
    com: [0.02, -0.005, 0.05]
    inertia: {xx: 0.014749345919265012, yy: 0.014816770556609975, zz: 0.00693388352412501,
              xy: -0.00021430634077532464, xz: 0.0014219018989936648, yz: 0.0012157096825285495}
  - name: link6            # URDF joint 'j6'
    parent: link5
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 1.25
    com: [0, 0, 0.052]
    inertia: {xx: 0.01538945373430552, yy: 0.012186493865556342, zz: 0.007424052400138137,
              xy: 0.000952585860507858, xz: 0.001488672007777587, yz: 0.001070139861810261}
  - name: link7            # URDF joint 'j7'
    parent: link6
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 1.5
    com: [0.01, -0.005, 0.054]
    inertia: {xx: 0.010253530333316998, yy: 0.013050945556166553, zz: 0.00769552411051645,
              xy: -0.00105776433813222, xz: 0.0002400593732785187, yz: 0.0008555281008647215}
  - name: link8            # URDF joint 'j8'
    parent: link7
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1.75
    com: [0.02, 0, 0.056]
    inertia: {xx: 0.011165687263772522, yy: 0.014550805251715775, zz: 0.0062835074845117005,
              xy: -0.0011737603104199077, xz: 0.0006986947480037461, yz: 0.001092532130407148}
  - name: link9            # URDF joint 'j9'
    parent: link8
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 2
    com: [0, -0.005, 0.058]
    inertia: {xx: 0.01184896350792945, yy: 0.011870288329401426, zz: 0.0067807481626691235,
              xy: -0.0001399685525674227, xz: 0.000887861187767113, yz: 0.0008227988059634445}
  - name: link10            # URDF joint 'j10'
    parent: link9
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 1
    com: [0.01, 0, 0.05]
    inertia: {xx: 0.012862711206675797, yy: 0.013310996840236405, zz: 0.0073262919530878,
              xy: -0.00027515836907493246, xz: 0.000957167660252493, yz: 0.0009898751525278047}
  - name: link11            # URDF joint 'j11'
    parent: link10
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 1.25
    com: [0.02, -0.005, 0.052]
    inertia: {xx: 0.013867431710268642, yy: 0.014754953578965665, zz: 0.007877614710765694,
              xy: -0.00039556145502383795, xz: 0.0010286204088611397, yz: 0.0011725637492007682}
  - name: link12            # URDF joint 'j12'
    parent: link11
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 1.5
    com: [0, 0, 0.054]
    inertia: {xx: 0.014477590662277445, yy: 0.012109743831056261, zz: 0.006412665506666293,
              xy: 0.0006664984846984812, xz: 0.0014903698866739492, yz: 0.0010724618414946685}
  - name: link13            # URDF joint 'j13'
    parent: link12
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 1.75
    com: [0.01, -0.005, 0.056]
    inertia: {xx: 0.01553998237360311, yy: 0.013504028025503427, zz: 0.00695598960089346,
              xy: 0.0004591191643193871, xz: 0.0015550402640542155, yz: 0.0012260714349160856}
  - name: link14            # URDF joint 'j14'
    parent: link13
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 2
    com: [0.02, 0, 0.058]
    inertia: {xx: 0.010310377217536621, yy: 0.014461091276425912, zz: 0.007228531506037464,
              xy: -0.0014059387051121141, xz: 0.00030335975036355407, yz: 0.0010449668492009492}
  - name: link15            # URDF joint 'j15'
    parent: link14
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 1
    com: [0, -0.005, 0.05]
    inertia: {xx: 0.010977774062212127, yy: 0.01181144491252788, zz: 0.007710781025259993,
              xy: -0.00034656620774510256, xz: 0.0005128931823778079, yz: 0.000709142648580473}
  - name: link16            # URDF joint 'j16'
    parent: link15
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 1.25
    com: [0.01, 0, 0.052]
    inertia: {xx: 0.011908190947038098, yy: 0.013283192060371467, zz: 0.00630861699259044,
              xy: -0.0004872544295910268, xz: 0.0009665509190675138, yz: 0.0009643323027750606}
  - name: link17            # URDF joint 'j17'
    parent: link16
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 1.5
    com: [0.02, -0.005, 0.054]
    inertia: {xx: 0.012904108247925334, yy: 0.014740947233946767, zz: 0.006854944518127895,
              xy: -0.0005883545346545309, xz: 0.0010402459968986166, yz: 0.0011383442010627675}
  - name: link18            # URDF joint 'j18'
    parent: link17
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 1.75
    com: [0, 0, 0.056]
    inertia: {xx: 0.013636163208921892, yy: 0.012018723396937084, zz: 0.007345113394141022,
              xy: 0.0004102295449096006, xz: 0.0011166464558353276, yz: 0.0009550588728134924}
  - name: link19            # URDF joint 'j19'
    parent: link18
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 2
    com: [0.01, -0.005, 0.058]
    inertia: {xx: 0.014689392507992423, yy: 0.013417735866498337, zz: 0.007892871625509237,
              xy: 0.00021778701859091163, xz: 0.001175690912412753, yz: 0.0011245729972433945}
  - name: link20            # URDF joint 'j20'
    parent: link19
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1
    com: [0.02, 0, 0.05]
    inertia: {xx: 0.01565093047618402, yy: 0.01486821452431149, zz: 0.006480854999504488,
              xy: 1.941100396306663e-05, xz: 0.001639519706275834, yz: 0.001342811836301238}
  - name: link21            # URDF joint 'j21'
    parent: link20
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 1.25
    com: [0, -0.005, 0.052]
    inertia: {xx: 0.010036447336913067, yy: 0.011761743506414925, zz: 0.006701809156672009,
              xy: -0.0005835215335551996, xz: 0.0005096043637787941, yz: 0.0007302330432177774}
  - name: link22            # URDF joint 'j22'
    parent: link21
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 1.5
    com: [0.01, 0, 0.054]
    inertia: {xx: 0.011033139144938801, yy: 0.013219507907970515, zz: 0.007247352947090686,
              xy: -0.0006842862151473057, xz: 0.0005771352932709285, yz: 0.0009048925344650111}
  - name: link23            # URDF joint 'j23'
    parent: link22
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 1.75
    com: [0.02, -0.005, 0.056]
    inertia: {xx: 0.012022194038928964, yy: 0.014679130256302457, zz: 0.007798675704768578,
              xy: -0.0007696096489030441, xz: 0.0006469645067660912, yz: 0.0010951982677349867}
  - name: link24            # URDF joint 'j24'
    parent: link23
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 2
    com: [0, 0, 0.058]
    inertia: {xx: 0.01272430013689382, yy: 0.011941973362437004, zz: 0.0063337265006691785,
              xy: 0.00012414216910022448, xz: 0.0011183443347316897, yz: 0.0009573808524978997}
  - name: link25            # URDF joint 'j25'
    parent: link24
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 1
    com: [0.01, -0.005, 0.05]
    inertia: {xx: 0.013765637503732936, yy: 0.013357311901370713, zz: 0.006877050594896346,
              xy: -5.1101378369865805e-05, xz: 0.0011807876484005214, yz: 0.001118453476364616}
  - name: link26            # URDF joint 'j26'
    parent: link25
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1.25
    com: [0.02, 0, 0.052]
    inertia: {xx: 0.01479562042994812, yy: 0.014778500549021625, zz: 0.007425879021030251,
              xy: -0.0002127673907291397, xz: 0.0012441847086356419, yz: 0.0012952465550950393}
  - name: link27            # URDF joint 'j27'
    parent: link26
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 1.5
    com: [0, -0.005, 0.054]
    inertia: {xx: 0.01550906448975309, yy: 0.012082806969994132, zz: 0.00790812854025278,
              xy: 0.0007623162447243403, xz: 0.0014585352423486058, yz: 0.0009405570554446414}
  - name: link28            # URDF joint 'j28'
    parent: link27
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 1.75
    com: [0.01, 0, 0.056]
    inertia: {xx: 0.0100786188853011, yy: 0.013191703128105579, zz: 0.006229677986593325,
              xy: -0.0008963822756634, xz: 0.0005865185520859486, yz: 0.000879349684712267}
  - name: link29            # URDF joint 'j29'
    parent: link28
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 2
    com: [0.02, -0.005, 0.058]
    inertia: {xx: 0.011058870576585658, yy: 0.01466512391128356, zz: 0.00677600551213078,
              xy: -0.0009624027285337362, xz: 0.0006585900948035686, yz: 0.001060978719596986}
  - name: link30            # URDF joint 'j30'
    parent: link29
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 1
    com: [0, 0, 0.05]
    inertia: {xx: 0.011882872683538267, yy: 0.011850952928317825, zz: 0.007266174388143907,
              xy: -0.00013212677068865606, xz: 0.0007446209038930681, yz: 0.0008399778838167238}
  - name: link31            # URDF joint 'j31'
    parent: link30
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 1.25
    com: [0.01, -0.005, 0.052]
    inertia: {xx: 0.012915047638122252, yy: 0.013271019742365624, zz: 0.007813932619512121,
              xy: -0.0002924335240983413, xz: 0.000801438296759059, yz: 0.001016955038691925}
  - name: link32            # URDF joint 'j32'
    parent: link31
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1.5
    com: [0.02, 0, 0.054]
    inertia: {xx: 0.013856833191219421, yy: 0.014741250815273204, zz: 0.006401915993507373,
              xy: -0.0004578575217901229, xz: 0.001263189722966999, yz: 0.001242699953943602}
  - name: link33            # URDF joint 'j33'
    parent: link32
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 1.75
    com: [0, -0.005, 0.056]
    inertia: {xx: 0.014567737764454029, yy: 0.012033105563881177, zz: 0.006899156671664796,
              xy: 0.0005253609189142428, xz: 0.0014552464237495913, yz: 0.0009616474500819453}
  - name: link34            # URDF joint 'j34'
    parent: link33
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 2
    com: [0.01, 0, 0.058]
    inertia: {xx: 0.015607069299281292, yy: 0.013448230238635239, zz: 0.0074447004620834725,
              xy: 0.00033853340003362777, xz: 0.00152721621072484, yz: 0.0011173490796219955}
  - name: link35            # URDF joint 'j35'
    parent: link34
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0.05, -0.06, 0.1]}}
    mass: 1
    com: [0.02, -0.005, 0.05]
    inertia: {xx: 0.010176956367589288, yy: 0.014603306933639247, zz: 0.007719736698771464,
              xy: -0.00114365784278225, xz: 0.00026530860467104274, yz: 0.001017832786269205}
  - name: link36            # URDF joint 'j36'
    parent: link35
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0, 0, 0.1]}}
    mass: 1.25
    com: [0, 0, 0.052]
    inertia: {xx: 0.010971009611510192, yy: 0.011774202893817746, zz: 0.006254787494672063,
              xy: -0.0004182141464980326, xz: 0.0007463187827894303, yz: 0.0008422998635011311}
  - name: link37            # URDF joint 'j37'
    parent: link36
    joint: {type: revolute, axis: [0, 0, 1],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0.05, -0.03, 0.1]}}
    mass: 1.5
    com: [0.01, -0.005, 0.054]
    inertia: {xx: 0.011991292633862765, yy: 0.013210595777237998, zz: 0.0067981115888992305,
              xy: -0.0005613219210591183, xz: 0.000806535032746828, yz: 0.001010835517813147}
  - name: link38            # URDF joint 'j38'
    parent: link37
    joint: {type: revolute, axis: [0, 1, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.04, 0.01, 0.1], rpy: [0, -0.06, 0.1]}}
    mass: 1.75
    com: [0.02, 0, 0.056]
    inertia: {xx: 0.01300152314498352, yy: 0.01465153683998334, zz: 0.007346940015033136,
              xy: -0.0006900359164823297, xz: 0.0008678547253268066, yz: 0.0011951346727374032}
  - name: link39            # URDF joint 'j39'
    parent: link38
    joint: {type: revolute, axis: [1, 0, 0],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0, 0.01, 0.1], rpy: [0.05, 0, 0.1]}}
    mass: 2
    com: [0, -0.005, 0.058]
    inertia: {xx: 0.013696548318736707, yy: 0.011974262147007631, zz: 0.007829189534255666,
              xy: 0.0003187632637365633, xz: 0.0010802784183602868, yz: 0.0008479912926989742}
  - name: link40            # URDF joint 'j40'
    parent: link39
    joint: {type: revolute, axis: [0, 0.6, 0.8],
            limits: {lower: -3, upper: 3, velocity: 2, effort: 100},
            origin: {xyz: [0.02, 0.01, 0.1], rpy: [0, -0.03, 0.1]}}
    mass: 1
    com: [0.01, 0, 0.05]
    inertia: {xx: 0.014652549039643591, yy: 0.013420425458770301, zz: 0.006427025501586112,
              xy: 0.00012643733951753295, xz: 0.0015365994695398604, yz: 0.001091806229869251}
tcp: {body: link40, xyz: [0, 0, 0]}
