# Fig. 3b: solid fraction phi(I) per C, law (phi0 - bphi I)(1 - cphi C)
# re-render: cd figures && gnuplot fig3b.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig3b.png'
set title "Fig. 3b:\nsolid fraction phi(I) per C, law (phi0 - bphi I)(1 - cphi C) (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'phi' noenhanced
set logscale x
set key outside right noenhanced
set grid
set datafile commentschars '#'
K = 0.001
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
phi0 = 0.798112
bphi = 0.230859
cphi = 0.00970069
model(x, c, i) = (phi0 - bphi*x)*(1 - cphi*c)
plot 'fig3b.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     model(x, 0, 0) with lines lc 1 notitle, \
     'fig3b.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     model(x, 0.5, 0) with lines lc 2 notitle, \
     'fig3b.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     model(x, 1, 0) with lines lc 3 notitle, \
     'fig3b.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     model(x, 2, 0) with lines lc 4 notitle, \
     'fig3b.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     model(x, 5, 0) with lines lc 5 notitle, \
     'fig3b.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     model(x, 10, 0) with lines lc 6 notitle
