semnet: 1
kind: network
ontology:
  semnet: 1
  name: apartment
  defaults:
    energy: 4
  nodes:
    place:
      label: Place
    living_room:
      label: Living Room
    bed_room:
      label: Bed Room
    kitchen:
      label: Kitchen
    storage_room:
      label: Storage Room
    furniture:
      label: Furniture
    sofa:
      label: Sofa
    table:
      label: Table
    chair:
      label: Chair
    sofa1:
      label: Sofa1
    table1:
      label: Table1
    chair1:
      label: Chair1
    chair2:
      label: Chair2
    chair3:
      label: Chair3
    movable_object:
      label: Movable Obj.
    box:
      label: Box
    ball:
      label: Ball
    box1:
      label: Box1
    ball1:
      label: Ball1
    color:
      label: Color
    blue:
      label: Blue
    red:
      label: Red
    green:
      label: Green
  links:
  - - living_room
    - place
    - is-a
  - - bed_room
    - place
    - is-a
  - - kitchen
    - place
    - is-a
  - - storage_room
    - place
    - is-a
  - - sofa
    - furniture
    - is-a
  - - table
    - furniture
    - is-a
  - - chair
    - furniture
    - is-a
  - - sofa1
    - sofa
    - is-a
  - - table1
    - table
    - is-a
  - - chair1
    - chair
    - is-a
  - - chair2
    - chair
    - is-a
  - - chair3
    - chair
    - is-a
  - - box
    - movable_object
    - is-a
  - - ball
    - movable_object
    - is-a
  - - box1
    - box
    - is-a
  - - ball1
    - ball
    - is-a
  - - blue
    - color
    - is-a
  - - red
    - color
    - is-a
  - - green
    - color
    - is-a
  tags:
    E200-0001:
    - box1
    - blue
    E200-0002:
    - ball1
    - red
    E200-0003:
    - box
    - red
    E200-0004:
    - ball
    - blue
    E200-0005:
    - red
    E200-0006:
    - ball1
    E200-1001:
    - living_room
    E200-1002:
    - bed_room
    E200-1003:
    - kitchen
    E200-1004:
    - storage_room
    E200-2001:
    - sofa1
    E200-2002:
    - table1
    E200-2003:
    - chair1
    E200-2004:
    - chair2
    E200-2005:
    - chair3
parameters:
  rate: 10.0
  decay_delay: 1.0
  energy: 4
  combine: sum
  min_activation: 0.001
  half_life: 0.5
contexts:
  moving_object:
    threshold: 0.6
    a_max: 0.950904392765
    learning:
      alpha: 0.05
      test: paper
      correction: holm
    sessions: {}
    weights:
      kitchen: 0.116279069767
      movable_object: 0.0981912144703
      box: 0.196382428941
      box1: 0.196382428941
      color: 0.196382428941
      blue: 0.196382428941
    nodes:
      place:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      living_room:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: true
        t: 6.2449979984
        df: 78.0
        t_crit: 2.70721071262
        p: 2.06650920677e-08
        kept: true
        weight: 0.0
      bed_room:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      kitchen:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.75
        sigma_l: 0.438529009654
        n_l: 40
        N_l: 30
        max_l: 1.0
        tested: true
        t: -2.36038737741
        df: 78.0
        t_crit: 1.99084706881
        p: 0.020754896219
        kept: true
        weight: 0.116279069767
      storage_room:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      furniture:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      sofa:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: true
        t: 6.2449979984
        df: 78.0
        t_crit: 2.64034001529
        p: 2.06650920677e-08
        kept: true
        weight: 0.0
      table:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: true
        t: 6.2449979984
        df: 78.0
        t_crit: 2.55694679515
        p: 2.06650920677e-08
        kept: true
        weight: 0.0
      chair:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      sofa1:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: true
        t: 6.2449979984
        df: 78.0
        t_crit: 2.44670610596
        p: 2.06650920677e-08
        kept: true
        weight: 0.0
      table1:
        mu_h: 0.5
        sigma_h: 0.506369683542
        n_h: 40
        N_h: 20
        max_h: 1.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: true
        t: 6.2449979984
        df: 78.0
        t_crit: 2.28549406493
        p: 2.06650920677e-08
        kept: true
        weight: 0.0
      chair1:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      chair2:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      chair3:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      movable_object:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.475
        sigma_l: 0.0438529009654
        n_l: 40
        N_l: 40
        max_l: 0.5
        tested: true
        t: -68.5054742338
        df: 78.0
        t_crit: 2.92218478006
        p: 1.92270358972e-71
        kept: true
        weight: 0.0981912144703
      box:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.95
        sigma_l: 0.0877058019307
        n_l: 40
        N_l: 40
        max_l: 1.0
        tested: true
        t: -68.5054742338
        df: 78.0
        t_crit: 2.88907670676
        p: 1.92270358972e-71
        kept: true
        weight: 0.196382428941
      ball:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      box1:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.95
        sigma_l: 0.0877058019307
        n_l: 40
        N_l: 40
        max_l: 1.0
        tested: true
        t: -68.5054742338
        df: 78.0
        t_crit: 2.85218815318
        p: 1.92270358972e-71
        kept: true
        weight: 0.196382428941
      ball1:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      color:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.95
        sigma_l: 0.0877058019307
        n_l: 40
        N_l: 40
        max_l: 1.0
        tested: true
        t: -68.5054742338
        df: 78.0
        t_crit: 2.8105788597
        p: 1.92270358972e-71
        kept: true
        weight: 0.196382428941
      blue:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.95
        sigma_l: 0.0877058019307
        n_l: 40
        N_l: 40
        max_l: 1.0
        tested: true
        t: -68.5054742338
        df: 78.0
        t_crit: 2.76291413663
        p: 1.92270358972e-71
        kept: true
        weight: 0.196382428941
      red:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
      green:
        mu_h: 0.0
        sigma_h: 0.0
        n_h: 40
        N_h: 0
        max_h: 0.0
        mu_l: 0.0
        sigma_l: 0.0
        n_l: 40
        N_l: 0
        max_l: 0.0
        tested: false
        t: 0.0
        df: 78.0
        t_crit: 1.99084706881
        p: 1.0
        kept: false
        weight: 0.0
