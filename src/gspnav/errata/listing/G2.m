%% Расчет координат и скоростей без ИО (Computation of coordinates and velocities without IE)
[RV, C2]=Func_VL_Int_NZ(W,Tst,[0,0,0]);
% Начальные условия (Initial conditions)
dV_X(:,1)=W(:,1);
dV_Y(:,1)=W(:,1);
dV_Z(:,1)=W(:,1);
dR_X(:,1)=W(:,1);
dR_Y(:,1)=W(:,1);
dR_Z(:,1)=W(:,1);
% Интегрирование навигационной задачи (Integration of the navigation problem)
for j=2:(size(DWX_FV,2))
    dr(1,:)=[0,0,0];
    dr_(1,:)=[0,0,0];
    dV(1,:)=[0,0,0];
    dg(1,:)=[0,0,0];
    S1g(1,:)=[0,0,0];
    S2g(1,:)=[0,0,0];
    g(1,:)=grav311(RV(1,2:4), C2);

    for i=2:max(size(W))
        dr_(i,:)=dr(i-1,:)+dV(i-1,:)*dt;
        R_(i,:)=RV(i,2:4)+dr_(i,:);
        g(i,:)=grav311(RV(i,2:4), C2);
        g_(i,:)=grav311(R_(i,:), C2);
        dg(i,:)=g_(i,)-g(i,:);
        S1g(i,:)=S1g(i-1,)+0.5*(dg(i,)+dg(i-1,))*dt;
        S2g(i,:)=S2g(i-1,)+0.5*(S1g(i,)+S1g(i-1,))*dt;

        dV_X(i,j)=DWX_FV(i,j)+S1g(i,1);
        dV_Y(i,j)=DWY_FV(i,j)+S1g(i,2);
        dV_Z(i,j)=DWZ_FV(i,j)+S1g(i,3);
        dV(i,:)=[dV_X(i,j),dV_Y(i,j),dV_Z(i,j)];
    end
end
dR_X(i,j)=DRX_FV(i,j)+S2g(i,1);
dR_Y(i,j)=DRY_FV(i,j)+S2g(i,2);
dR_Z(i,j)=DRZ_FV(i,j)+S2g(i,3);
dr(i,:)=[dR_X(i,j),dR_Y(i,j),dR_Z(i,j)];
end
clear S1g S2g dg
end
clear dV g g_i j R_dr dr_dt
