# Fig. 2d: regime map, markers coloured by the measured g = mu/mu_d(I), background the law g(C, W)
# re-render: cd figures && gnuplot fig2d.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2d.png'
set title "Fig. 2d:\nregime map, markers coloured by the measured g = mu/mu_d(I), background\nthe law g(C, W) (K = 0.001)" noenhanced
set xlabel 'C' noenhanced
set ylabel 'W = C sqrt(K) / I' noenhanced
set logscale x
set logscale y
set key top left opaque box noenhanced
set grid
set datafile commentschars '#'
set arrow from 1, graph 0 to 1, graph 1 nohead lc 'white' lw 2 front
set arrow from graph 0, first 1 to graph 1, first 1 nohead lc 'white' lw 2 front
set xrange [0.25:20]
set yrange [0.0263523:126.491]
set palette rgb 33,13,10
set cbrange [1:3.86745]
set cblabel 'g' noenhanced
clip(v) = v < 0 ? 0 : v > 1 ? 1 : v
frac(v) = clip((v - 1) / (3.86745 - 1))
rgb(f) = int(255*clip(abs(2*f - 0.5)))*65536 + int(255*clip(sin(pi*f)))*256 + int(255*clip(cos(pi/2*f)))
plot 'fig2d.law.dat' using 1:2:(rgb(frac($3))) with points pt 5 ps 1.5 lc rgb variable title 'g(C, W) at our constants (background)', \
     'fig2d.dat' using 1:2:6 with points pt 7 ps 2 lc palette title 'DEM', \
     'fig2d.dat' using 1:2 with points pt 6 ps 2 lc 'black' notitle, \
     x with lines dt 2 lw 2 lc 'black' title 'C = W'
