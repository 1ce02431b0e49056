Problem Description
    title = "towopt operations study: payout 200 -> 500 m at 1 m/s"
    type  = towing

Analysis Parameters
    duration           = 1500
    time-step          = 0.2
    dynamic-relaxation = 1.0
    dynamic-iterations = 40
    static-relaxation  = 0.5
    static-iterations  = 4000
    tolerance          = 1e-6
    static-solution    = relaxation
    dynamic-integration = spatial

Environment
    rho     = 1025
    gravity = 9.81

Buoys
   towship  type = ship
   sled     type = sphere
            d = 0.736
            m = 1135
            buoyancy = 4448
            Cdn = 0.77
            Cdt = 0.77

Materials
   cable    d = 0.0173
            m = 1.12
            Cdn = 1.5
            Cdt = 0.01
            EA = 1.2717e+07
            EI = 237.88
            GJ = 10

Layout
   terminal = {
      buoy = sled
   }
   segment = {
      length   = 200
      nodes    = (41, 1.0)
      material = cable
      top-spool-length = 310
      top-spool-nodes  = (63, 1.0)
      top-spool-pay    = t <= 20 ? 0 : (t <= 25 ? 0.2*(t - 20) : (t <= 320 ? 1 : (t <= 325 ? 0.2*(325 - t) : 0)))
   }
   terminal = {
      buoy    = towship
      x-speed = 1.543332
   }

End
